"""NEES of the EKF's beta and terminal accuracy of ``proposed`` over seeds, per filter remedy.

For each variant of the ``[ekf]`` table (the paper's filter; a wider or narrower initial beta
covariance; an iterated first update; more or less beta process noise) ``proposed`` flies the
scenario with seeds 0..N-1 on the point-mass plant. Printed per variant: the seed-averaged
NEES at t = 1 s, its mean over 0-30 s and over the flight, the fraction of steps whose
seed-average lies in the 95 % band of an N-run average (chi2(4 N) / N), and the mean and worst
absolute terminal errors.

    python benchmarks/ekf_consistency.py scenarios/paper_comparison.toml --seeds 10
"""

from __future__ import annotations

import argparse
import copy

import numpy as np
from scipy import stats

from harness.config.scenario import scenario_from_dict
from harness.run.single import prepare
from harness.sim.closed_loop import run_method

VARIANTS = {
    "paper (default)": {},
    "p0_beta 0.30": {"p0_beta": 0.30},
    "p0_beta 0.05": {"p0_beta": 0.05},
    "iterated first update (5)": {"first_update_iterations": 5},
    "process_std_beta 0.005": {"process_std_beta": 0.005},
    "process_std_beta 0.0005": {"process_std_beta": 0.0005},
}


def main() -> None:
    """Print the beta NEES and the terminal errors of each EKF variant over the seeds."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--method", default="proposed")
    args = parser.parse_args()
    base, model, ref = prepare(args.scenario)
    n = args.seeds
    lo, hi = stats.chi2.ppf([0.025, 0.975], 4 * n) / n
    print(
        f"{base.name}: {args.method}, seeds 0..{n - 1}; 95 % band of the {n}-run mean NEES "
        f"[{lo:.2f}, {hi:.2f}]"
    )
    print(
        f"{'variant':28s} {'NEES t=1s':>10s} {'0-30 s':>8s} {'flight':>8s} {'in band':>8s}"
        f" {'|dh| mean/max m':>16s} {'|dv| mean/max':>14s} {'|dgam| mean/max deg':>20s}"
    )
    for label, ekf in VARIANTS.items():
        data = copy.deepcopy(base.to_dict())
        data["ekf"].update(ekf)
        nees, term = [], []
        for seed in range(n):
            data["seed"] = seed
            s = scenario_from_dict(data, base.path)
            r = run_method(args.method, s, model, ref, np.random.default_rng(seed))
            nees.append(r.beta_nees)
            term.append([r.terminal["dh_m"], r.terminal["dv_mps"], r.terminal["dgamma_deg"]])
        t = np.array(r.t_s)
        mean = np.mean(np.array(nees), axis=0)
        a = np.abs(np.array(term))
        at1 = mean[np.argmin(np.abs(t - 1.0))]
        early = mean[t <= 30.0].mean()
        inside = np.mean((mean >= lo) & (mean <= hi))
        print(
            f"{label:28s} {at1:10.1f} {early:8.2f} {mean.mean():8.2f} {inside:8.0%}"
            f" {a[:, 0].mean():7.2f}/{a[:, 0].max():7.2f}"
            f" {a[:, 1].mean():6.2f}/{a[:, 1].max():6.2f}"
            f" {a[:, 2].mean():9.4f}/{a[:, 2].max():8.4f}"
        )


if __name__ == "__main__":
    main()
