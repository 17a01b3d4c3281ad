r"""Accuracy of the rare-event estimators over seeds, on limit states with known P(fail).

For each case (the linear limit state in 4 standard normals at beta = 3, 4, 4.265 (P = 1e-5),
4.5, and the four-branch series system, k = 7) and each method (``subset``, ``is``),
``harness.studies.rare_events.estimate`` runs with seeds 0..N-1 and a budget of evaluations.
Printed per row, as a Markdown table: the known P, the mean estimate over seeds and its ratio
to P, the spread over seeds (sample std / mean, ddof = 1), the mean reported CoV and the ratio
spread / reported CoV, the largest number of evaluations, and how many seeds' 95 % intervals
hold P. The issue's criteria, checked on every row: mean within 20 % of P, at most 1e4
evaluations, spread within a factor 2 of the reported CoV (0.5 <= ratio <= 2). Exit code 0
when every row meets them, 1 otherwise. Two more rows, not criteria, show ``is`` started from
two given failing points (cross-entropy IS): near the design point of the linear state, and on
one branch of the four-branch system (whose other three branches it does not find)::

    PYTHONPATH=$PWD python benchmarks/rare_events.py --seeds 10 --budget 10000
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from harness.studies.rare_events import estimate  # noqa: E402
from tests.fixtures.limit_states import (  # noqa: E402
    four_branch,
    four_branch_exact,
    linear,
    linear_exact,
)

MEAN_TOL = 0.20
SPREAD_FACTOR = 2.0
MAX_EVALUATIONS = 10_000


def _cases() -> list[tuple[str, object, int, float]]:
    out = []
    for beta in (3.0, 4.0, 4.265, 4.5):
        out.append((f"linear, n = 4, beta = {beta:g}", linear(beta), 4, linear_exact(beta)))
    out.append(("four-branch, k = 7", four_branch, 2, four_branch_exact()))
    return out


def main(argv: list[str] | None = None) -> int:
    """Run every case and method over the seeds, print the table; 0 if all criteria hold."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--budget", type=int, default=MAX_EVALUATIONS)
    parser.add_argument("--methods", default="subset,is")
    args = parser.parse_args(argv)
    print(
        "| case | method | P known | mean P^ | mean/P | spread | reported CoV | spread/CoV "
        "| max evals | CI holds P | meets |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    all_ok = True
    tic = time.perf_counter()
    for name, g, d, p_true in _cases():
        marginals = [{"dist": "normal", "mean": 0.0, "std": 1.0}] * d
        for method in args.methods.split(","):
            runs = [
                estimate(g, marginals, method=method, budget=args.budget, seed=s)
                for s in range(args.seeds)
            ]
            p = np.array([r.probability for r in runs])
            cov = np.array([r.coefficient_of_variation for r in runs])
            evals = max(r.evaluations for r in runs)
            covered = sum(
                r.confidence_interval[0] <= p_true <= r.confidence_interval[1] for r in runs
            )
            mean = float(p.mean())
            spread = float(p.std(ddof=1) / mean)
            ratio = spread / float(cov.mean())
            ok = (
                abs(mean / p_true - 1.0) <= MEAN_TOL
                and evals <= MAX_EVALUATIONS
                and 1.0 / SPREAD_FACTOR <= ratio <= SPREAD_FACTOR
            )
            all_ok &= ok
            print(
                f"| {name} | {method} | {p_true:.4e} | {mean:.4e} | {mean / p_true:.3f} "
                f"| {spread:.3f} | {cov.mean():.3f} | {ratio:.2f} | {evals} "
                f"| {covered}/{len(runs)} | {'yes' if ok else 'NO'} |"
            )
    # informative rows: importance sampling from given failing points (cross entropy)
    extra = [
        (
            "linear, beta = 4.265, from 2 points",
            linear(4.265),
            4,
            linear_exact(4.265),
            np.array([[2.2, 2.1, 2.0, 2.3], [2.0, 2.2, 2.1, 2.4]]),
        ),
        (
            "four-branch, from 2 points on one branch",
            four_branch,
            2,
            four_branch_exact(),
            np.array([[2.3, 2.2], [2.4, 2.0]]),
        ),
    ]
    for name, g, d, p_true, pts in extra:
        marginals = [{"dist": "normal", "mean": 0.0, "std": 1.0}] * d
        runs = [
            estimate(g, marginals, method="is", budget=args.budget, seed=s, from_points=pts)
            for s in range(args.seeds)
        ]
        p = np.array([r.probability for r in runs])
        cov = np.array([r.coefficient_of_variation for r in runs])
        covered = sum(r.confidence_interval[0] <= p_true <= r.confidence_interval[1] for r in runs)
        mean = float(p.mean())
        spread = float(p.std(ddof=1) / mean)
        print(
            f"| {name} | is (cross entropy) | {p_true:.4e} | {mean:.4e} | {mean / p_true:.3f} "
            f"| {spread:.3f} | {cov.mean():.3f} | {spread / cov.mean():.2f} "
            f"| {max(r.evaluations for r in runs)} | {covered}/{len(runs)} | (not a criterion) |"
        )
    wall = time.perf_counter() - tic
    print(f"\n{args.seeds} seeds, budget {args.budget}, {wall:.1f} s wall; all rows meet: {all_ok}")
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
