"""scripts/quality_roc_study.py's post-processing on data/quality_roc_small.csv (14 rows of the
study, docs/quality_roc.csv: three rugby grasps that hold, one that could not be built, and ten
bottle grasps (detergent_a), six of which fail; one has no torque-limited epsilon). Needs Debian's
python3-numpy and python3-matplotlib, as the script does."""
import itertools
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")
sys.path.insert(0, SCRIPTS)
import quality_roc_study  # noqa: E402

CSV = os.path.join(HERE, "data", "quality_roc_small.csv")


def pairwise_auc(scores, labels):
    """The AUC by its definition: over every (hold, fail) pair, 1 when the hold scores higher,
    1/2 on a tie; NaN scores lowest."""
    def key(s):
        return -math.inf if math.isnan(s) else s

    pos = [key(s) for s, y in zip(scores, labels) if y]
    neg = [key(s) for s, y in zip(scores, labels) if not y]
    wins = sum(1.0 if p > n else 0.5 if p == n else 0.0 for p, n in itertools.product(pos, neg))
    return wins / (len(pos) * len(neg))


class AucTest(unittest.TestCase):
    def test_separated_reversed_and_tied_scores(self):
        auc = quality_roc_study.auc
        self.assertEqual(auc([1, 2, 3, 4], [False, False, True, True]), 1.0)
        self.assertEqual(auc([4, 3, 2, 1], [False, False, True, True]), 0.0)
        self.assertEqual(auc([5, 5, 5, 5], [False, True, False, True]), 0.5)
        # Holds {2, 3} against fails {1, 2}: 1 + 1/2 + 1 + 1 of 4 pairs.
        self.assertEqual(auc([1, 2, 2, 3], [False, True, False, True]), 0.875)
        # NaN ranks lowest: a hold without a score loses to every fail.
        self.assertEqual(auc([float("nan"), 1, 2], [True, False, False]), 0.0)

    def test_one_class_has_no_auc(self):
        self.assertTrue(math.isnan(quality_roc_study.auc([1, 2], [True, True])))

    def test_roc_curve_runs_from_origin_to_one_one(self):
        fpr, tpr = quality_roc_study.roc_curve([1, 2, 2, 3], [False, True, False, True])
        self.assertEqual((fpr[0], tpr[0], fpr[-1], tpr[-1]), (0, 0, 1, 1))
        # The trapezoid area under the curve is the AUC (ties are a diagonal step).
        area = sum((fpr[k + 1] - fpr[k]) * (tpr[k + 1] + tpr[k]) / 2 for k in range(len(fpr) - 1))
        self.assertAlmostEqual(area, 0.875, places=12)


class StudyTest(unittest.TestCase):
    def setUp(self):
        self.scenarios, self.columns, self.passed = quality_roc_study.read_study(CSV)

    def test_only_built_rows_are_read(self):
        self.assertEqual(len(self.passed), 13)
        self.assertNotIn("rugby_semisymmetric", self.scenarios)
        self.assertEqual(int((~self.passed).sum()), 6)
        self.assertEqual(sum(math.isnan(v) for v in self.columns["epsilon_torque_limited"]), 1)

    def test_every_metric_equals_the_pairwise_definition(self):
        for column, _ in quality_roc_study.METRICS:
            scores = list(self.columns[column])
            self.assertEqual(quality_roc_study.auc(scores, list(self.passed)),
                             pairwise_auc(scores, list(self.passed)), column)

    def test_bootstrap_interval_is_seeded_and_holds_the_auc(self):
        scores, labels = self.columns["capacity"], self.passed
        first = quality_roc_study.auc_interval(scores, labels, resamples=200)
        self.assertEqual(first, quality_roc_study.auc_interval(scores, labels, resamples=200))
        self.assertLessEqual(first[0], quality_roc_study.auc(scores, labels))
        self.assertGreaterEqual(first[1], quality_roc_study.auc(scores, labels))

    def test_table_and_figure(self):
        with tempfile.TemporaryDirectory() as out:
            table = subprocess.run([sys.executable, os.path.join(SCRIPTS, "quality_roc_study.py"),
                                    "analyse", CSV, out], check=True, capture_output=True,
                                   text=True).stdout.splitlines()
            self.assertTrue(os.path.getsize(os.path.join(out, "figures", "quality_roc.png")) > 0)
        blank = table.index("")
        closure = {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
                   for line in table[blank + 3:]}
        # detergent_a: one force-closure grasp (it fails), nine others of which four hold.
        self.assertEqual(closure["detergent_a"], ["1", "0", "9", "4"])
        self.assertEqual(closure["rugby_*"], ["3", "3", "0", "0"])
        table = table[:blank]
        rows = {line.split("|")[1].strip(): line.split("|")[2:-1] for line in table[2:]}
        self.assertEqual(sorted(rows), ["all", "detergent_*", "detergent_a", "rugby_*",
                                        "rugby_symmetric"])
        n, fail, *cells = [c.strip() for c in rows["detergent_a"]]
        self.assertEqual((n, fail), ("10", "6"))
        mask = [s == "detergent_a" for s in self.scenarios]
        for (column, _), cell in zip(quality_roc_study.METRICS, cells):
            scores = [s for s, m in zip(self.columns[column], mask) if m]
            labels = [p for p, m in zip(self.passed, mask) if m]
            self.assertEqual(cell.split(" [")[0], f"{pairwise_auc(scores, labels):.3f}", column)
        # Every rugby grasp holds: no AUC.
        self.assertEqual([c.strip() for c in rows["rugby_*"]][2:], ["-"] * 5)

    def test_missing_column_is_an_error_naming_the_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            bad = os.path.join(tmp, "bad.csv")
            with open(bad, "w") as f:
                f.write("scenario,verdict,error,epsilon_l1\nrugby_symmetric,pass,,0.1\n")
            with self.assertRaises(SystemExit) as e:
                quality_roc_study.read_study(bad)
        self.assertEqual(str(e.exception), bad + ": missing column epsilon_linf")


if __name__ == "__main__":
    unittest.main()
