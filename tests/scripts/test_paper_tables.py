"""scripts/paper_tables.py on a two-contact pinch written by hand (data/pinch_*.json): contact 1
at (-0.05, 0, 0) pushes with (2, 0, 1) N along its normal (1, 0, 0); contact 2 at (0.05, 0, 0)
has the non-unit normal (-2, 0, 0) and pushes with (-1, 0, 1) N, so f.n = 1 N, ||f_t|| = 1 N and
its friction use at mu = 0.5 is 2. The forces sum to (1, 0, 2) N against a weight of (0, 0, -2)
N: the residual is (1, 0, 0) N and zero moment."""
import json
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")
sys.path.insert(0, SCRIPTS)
import paper_tables  # noqa: E402

PROBLEM = os.path.join(HERE, "data", "pinch_problem.json")
ANSWER = os.path.join(HERE, "data", "pinch_answer.json")


def load(path):
    with open(path) as f:
        return json.load(f)


class TableTest(unittest.TestCase):
    def setUp(self):
        self.lines = paper_tables.table(load(PROBLEM), load(ANSWER), PROBLEM, ANSWER).splitlines()

    def test_heading(self):
        self.assertEqual(self.lines[0], "method `exact`, cost `linf`: status `optimal`, objective "
                         "0.5000, FDI 1.000, wrench residual 0.0")

    def test_per_contact_rows(self):
        # m_1 = p_1 x f_1 = (0, 0.05, 0); f.n = 2, friction use 1 / (0.5 * 2) = 1.
        self.assertEqual(self.lines[4], "| f_1 (left thumb) | 2.000 | 0.000 | 1.000 | 0.000 | "
                         "0.050 | 0.000 | 2.000 | 1.000 |")
        # m_2 = (0, -0.05, 0); the normal is normalised before f.n and the use are taken.
        self.assertEqual(self.lines[5], "| f_2 (right index) | -1.000 | 0.000 | 1.000 | 0.000 | "
                         "-0.050 | 0.000 | 1.000 | 2.000 |")

    def test_sums_and_residual(self):
        self.assertEqual(self.lines[6], "| **Σ** | 1.000 | 0.000 | 2.000 | 0.000 | 0.000 | 0.000 "
                         "| | |")
        self.assertEqual(self.lines[8], "| Σ + w_e | 1.0e+00 | 0.0e+00 | 0.0e+00 | 0.0e+00 | "
                         "0.0e+00 | 0.0e+00 | | |")

    def test_a_pulling_contact_says_so(self):
        answer = load(ANSWER)
        answer["contacts"][0]["force"] = [-1.0, 0.0, 0.0]
        line = paper_tables.table(load(PROBLEM), answer, PROBLEM, ANSWER).splitlines()[4]
        self.assertTrue(line.endswith("| -1.000 | pulls |"), line)

    def test_a_soft_finger_moment_adds_along_the_normal(self):
        answer = load(ANSWER)
        answer["contacts"][1]["moment_n"] = 0.5
        line = paper_tables.table(load(PROBLEM), answer, PROBLEM, ANSWER).splitlines()[5]
        # 0.5 N m about the unit normal (-1, 0, 0) adds -0.5 to m_x.
        self.assertIn("| -0.500 | -0.050 | 0.000 |", line)

    def test_contact_count_mismatch_names_both_files(self):
        answer = load(ANSWER)
        answer["contacts"].pop()
        with self.assertRaises(SystemExit) as e:
            paper_tables.table(load(PROBLEM), answer, PROBLEM, ANSWER)
        self.assertIn(ANSWER + ": contacts: 1 entries", str(e.exception))
        self.assertIn(PROBLEM, str(e.exception))


class CommandLineTest(unittest.TestCase):
    def test_title_then_one_table_per_answer(self):
        out = subprocess.run([sys.executable, os.path.join(SCRIPTS, "paper_tables.py"), "--title",
                              "pinch", PROBLEM, ANSWER, ANSWER], check=True, capture_output=True,
                             text=True).stdout.splitlines()
        self.assertEqual(out[0], "### pinch")
        self.assertEqual(sum(line.startswith("method `exact`") for line in out), 2)

    def test_missing_key_is_an_error_naming_the_file_and_key(self):
        r = subprocess.run([sys.executable, os.path.join(SCRIPTS, "paper_tables.py"), ANSWER,
                            ANSWER], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(ANSWER + ": wrench: missing", r.stderr)


if __name__ == "__main__":
    unittest.main()
