"""Cost of judging a run with requirements, against the run itself (issue 18, section 5).

    python benchmarks/requirements_speed.py [--repeat 20]

On paper_comparison, point mass, ``proposed``: the wall of one run (best of ``--repeat``, after
a warm-up), then the best of ``--repeat`` of

- ``judge_default``: ``RunResult.signal_history`` + ``requirement_signals`` +
  ``evaluate_default`` on the default set (numpy), the cost a run pays for its verdict;
- ``rtamt_default``: the same set through RTAMT (``evaluate``);
- one line per user formula through RTAMT (after its first, parsing, evaluation).

Nothing is asserted: timings on a shared machine are noisy; the ratio is printed.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
USER_FORMULAS = (
    ("always[100:230] (abs(h_m - h_ref_m) <= 50)", 50.0),
    ("eventually[100:120] (always (abs(h_m - h_ref_m) <= 50))", 50.0),
    ("always[30:250] (alpha_deg <= 12)", 12.0),
    ("always (q_kpa <= 150)", 150.0),
)


def _best(f, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        tic = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - tic)
    return best


def main() -> None:
    """Print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args()

    from harness.config.scenario import bounds_dict
    from harness.results import requirements as R
    from harness.run.single import prepare
    from harness.sim.closed_loop import run_method

    scenario, model, ref = prepare(ROOT / "scenarios" / "paper_comparison.toml")
    bounds = bounds_dict(scenario.bounds)
    reqs = R.default_requirements(bounds, plant="point_mass")
    beta_limit = scenario.ekf.beta_limit
    holder = {}

    def fly():
        holder["res"] = run_method("proposed", scenario, model, ref, np.random.default_rng(0))

    fly()
    run_s = _best(fly, args.repeat)
    res = holder["res"]

    def judge():
        sig = R.requirement_signals(res.signal_history(), beta_limit=beta_limit, bounds=bounds)
        return R.evaluate_default(reqs, sig, t_s=sig["t_s"], bounds=bounds)

    judge()
    judge_s = _best(judge, args.repeat)
    sig = R.requirement_signals(res.signal_history(), beta_limit=beta_limit, bounds=bounds)
    R.evaluate(reqs, sig, t_s=sig["t_s"])
    rtamt_s = _best(lambda: R.evaluate(reqs, sig, t_s=sig["t_s"]), max(3, args.repeat // 4))
    print(f"load: {os.getloadavg()[0]:.2f} (1 min), {len(sig['t_s'])} samples")
    print(f"proposed run       {1e3 * run_s:8.2f} ms")
    print(f"judge_default      {1e3 * judge_s:8.3f} ms  ({100 * judge_s / run_s:.1f} % of the run)")
    n_fail = sum(r.enabled for r in reqs)
    print(f"rtamt_default      {1e3 * rtamt_s:8.2f} ms  ({n_fail} requirements)")
    for formula, scale in USER_FORMULAS:
        req = [R.Requirement("user", formula, scale)]
        R.evaluate(req, sig, t_s=sig["t_s"])
        s = _best(lambda req=req: R.evaluate(req, sig, t_s=sig["t_s"]), max(3, args.repeat // 4))
        print(f"rtamt {1e3 * s:8.2f} ms  {formula}")


if __name__ == "__main__":
    main()
