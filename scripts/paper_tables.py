#!/usr/bin/env python3
"""Tables after the paper's Tables I and II from `bigrasp export-problem` + `bigrasp solve`.

Usage: scripts/paper_tables.py [--title TEXT] PROBLEM.json ANSWER.json [ANSWER.json ...]

For each answer, a Markdown table with one row per contact i: the force f_i it applies to the
object (N, world frame), its moment (p_i - c) x f_i about the object's centre of mass c (N m;
plus n_i m_n for a soft finger), and two per-finger checks the paper's single summed cone
constraint (eq. 11) does not make: the normal component f_i . n_i (negative = the finger
pulls) and the friction use ||f_t|| / (mu f_n) (> 1 = outside its own cone). Then the sum over
the contacts, the external wrench w_e, and the residual sum + w_e (0 at equilibrium, eq. 1).
Everything is computed here from the two JSON files; nothing is copied from the paper.
"""
import argparse
import json
import math
import sys


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def norm(a):
    return math.sqrt(dot(a, a))


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    text = f"{v:.{digits}f}"
    return "0.000" if text in ("-0.000",) else text


def load(path, what):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"paper_tables.py: {path}: cannot read the {what}: {e}")


def table(problem, answer, problem_path, answer_path):
    pcs = problem["contacts"]
    acs = answer.get("contacts") or []
    if len(acs) != len(pcs):
        sys.exit(f"paper_tables.py: {answer_path}: contacts: {len(acs)} entries, "
                 f"the problem {problem_path} has {len(pcs)}")
    c = problem.get("reference_point", [0.0, 0.0, 0.0])
    w_e = problem["wrench"]
    mu = problem["mu"]
    lines = []
    head = (f"method `{answer.get('method')}`, cost `{answer.get('cost')}`: status "
            f"`{answer.get('status')}`")
    if answer.get("reason"):
        head += f" ({answer['reason']})"
    head += (f", objective {fmt(answer.get('objective'), 4)}, FDI {fmt(answer.get('fdi'))}, "
             f"wrench residual {answer.get('wrench_residual')}")
    lines.append(head)
    lines.append("")
    lines.append("| contact | f_x | f_y | f_z | m_x | m_y | m_z | f.n | ‖f_t‖/(μ f_n) |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    total = [0.0] * 6
    for i, (pc, ac) in enumerate(zip(pcs, acs)):
        f = ac["force"]
        n = pc["normal"]
        n_unit = [x / norm(n) for x in n]
        m = cross(sub(pc["point"], c), f)
        m_n = ac.get("moment_n")
        if m_n:
            m = [a + m_n * b for a, b in zip(m, n_unit)]
        f_n = dot(f, n_unit)
        f_t = norm(sub(f, [f_n * x for x in n_unit]))
        use = f_t / (mu * f_n) if f_n > 0 and mu > 0 else math.inf
        for k in range(3):
            total[k] += f[k]
            total[3 + k] += m[k]
        label = f"f_{i + 1} ({pc.get('hand', '?')} {pc.get('finger', '?')})"
        use_text = fmt(use) if math.isfinite(use) else ("pulls" if f_n < 0 else "-")
        lines.append(f"| {label} | " + " | ".join(fmt(v) for v in f + m) +
                     f" | {fmt(f_n)} | {use_text} |")
    residual = [a + b for a, b in zip(total, w_e)]
    lines.append("| **Σ** | " + " | ".join(fmt(v) for v in total) + " | | |")
    lines.append("| **w_e** | " + " | ".join(fmt(v) for v in w_e) + " | | |")
    lines.append("| Σ + w_e | " + " | ".join(f"{v:.1e}" for v in residual) + " | | |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--title", default="")
    parser.add_argument("problem")
    parser.add_argument("answers", nargs="+")
    args = parser.parse_args()
    problem = load(args.problem, "problem")
    for key in ("contacts", "wrench", "mu"):
        if key not in problem:
            sys.exit(f"paper_tables.py: {args.problem}: {key}: missing")
    out = []
    if args.title:
        out.append(f"### {args.title}")
        out.append("")
    for path in args.answers:
        out.append(table(problem, load(path, "answer"), args.problem, path))
        out.append("")
    print("\n".join(out))


if __name__ == "__main__":
    main()
