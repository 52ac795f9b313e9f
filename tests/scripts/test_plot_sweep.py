"""scripts/plot_sweep.py on data/sweep_small.csv (see test_sweep_results.py): what it reads from
the CSV, and the figures it writes from it. Needs Debian's python3-matplotlib, as the script
does."""
import filecmp
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")
sys.path.insert(0, SCRIPTS)
import plot_sweep  # noqa: E402

CSV = os.path.join(HERE, "data", "sweep_small.csv")


class ReadTest(unittest.TestCase):
    def setUp(self):
        self.rows = plot_sweep.read_rows(CSV)

    def test_scenarios_in_first_appearance_order(self):
        self.assertEqual(plot_sweep.scenarios_of(self.rows, "rugby"), ["rugby_symmetric"])
        self.assertEqual(plot_sweep.scenarios_of(self.rows, "detergent"), ["detergent_a"])

    def test_series_is_by_step_from_one_with_optimal_flags(self):
        xs, ys, ok = plot_sweep.series(self.rows, "rugby_symmetric", "exact", "l2", "h_right")
        self.assertEqual((xs, ys, ok), ([1, 2], [0.8, 0.9], [True, True]))
        xs, ys, ok = plot_sweep.series(self.rows, "rugby_symmetric", "paper", "l2", "fdi")
        self.assertEqual((xs, ok), ([1], [False]))
        self.assertNotEqual(ys[0], ys[0])  # nan: numerical_error has no FDI

    def test_missing_column_is_an_error_naming_the_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            bad = os.path.join(tmp, "bad.csv")
            with open(bad, "w") as f:
                f.write("scenario,step\nrugby_symmetric,0\n")
            with self.assertRaises(SystemExit) as e:
                plot_sweep.read_rows(bad)
        self.assertIn(bad + ": no rows or missing columns", str(e.exception))


class FiguresTest(unittest.TestCase):
    def run_script(self, out_dir):
        out = subprocess.run([sys.executable, os.path.join(SCRIPTS, "plot_sweep.py"), CSV,
                              out_dir], check=True, capture_output=True, text=True).stdout
        return sorted(os.path.basename(p) for p in out.split())

    def test_both_methods_and_the_comparison_as_png_and_svg_identical_between_runs(self):
        with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
            names = self.run_script(a)
            self.assertEqual(names, sorted(f"fig5_{stem}.{ext}"
                                           for stem in ("paper", "exact", "paper_vs_exact")
                                           for ext in ("png", "svg")))
            for name in names:
                self.assertGreater(os.path.getsize(os.path.join(a, name)), 1000, name)
            self.run_script(b)
            for name in names:
                if name.endswith(".svg"):
                    self.assertTrue(filecmp.cmp(os.path.join(a, name), os.path.join(b, name),
                                                shallow=False), name)


if __name__ == "__main__":
    unittest.main()
