"""T-MPSP against the NMPC optimum on the same windows, along a closed-loop ``proposed`` run.

Every guidance step of ``proposed`` (EKF + T-MPSP, QP treatment) is intercepted: the window it
solves (estimate, beta, reference outputs, warm start, last alpha) is also solved to convergence
by :class:`guidance.nmpc.WindowNmpc` from the same warm start. Printed: the first-control
difference and the ratio of T-MPSP's window cost J to the optimum J, both for the first
transient windows and for steady flight, and each solver's time on the same windows.

    python benchmarks/nmpc_window.py scenarios/paper_comparison.toml [--transient-s 10]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import guidance.laws as laws
from guidance.nmpc import WindowNmpc
from harness.run.single import prepare
from harness.sim.closed_loop import run_method


def main() -> None:
    """Compare the T-MPSP and NMPC solutions of the same windows along a proposed run."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--transient-s", type=float, default=10.0)
    parser.add_argument("--steady-from-s", type=float, default=60.0)
    args = parser.parse_args()
    scenario, model, ref = prepare(args.scenario)
    g = scenario.guidance
    nlp = WindowNmpc(model, scenario.bounds, g, g.period_s)
    rows = []
    original = laws.solve_window

    def intercept(model_, x1, y_ref, u_init, beta, bounds, settings_, **kw):
        tic = time.perf_counter()
        sol = original(model_, x1, y_ref, u_init, beta, bounds, settings_, **kw)
        t_tm = time.perf_counter() - tic
        tic = time.perf_counter()
        opt = nlp.solve(x1, y_ref, u_init, beta, kw.get("alpha_prev_rad"))
        t_nm = time.perf_counter() - tic
        j_tm = nlp.cost(sol.u, x1, y_ref, u_init, beta)
        rows.append((sol.u[0], opt.u[0], j_tm, opt.cost, opt.success, t_tm, t_nm))
        return sol

    laws.solve_window = intercept
    try:
        run = run_method("proposed", scenario, model, ref, np.random.default_rng(scenario.seed))
    finally:
        laws.solve_window = original
    t = np.array(run.t_s)
    u_tm = np.array([r[0] for r in rows])
    u_nm = np.array([r[1] for r in rows])
    ratio = np.array([r[2] / r[3] for r in rows])
    ok = np.array([r[4] for r in rows])
    d_alpha = np.degrees(np.abs(u_tm[:, 0] - u_nm[:, 0]))
    d_thr = np.abs(u_tm[:, 1] - u_nm[:, 1])
    print(f"{scenario.name}: {len(rows)} windows of proposed, NMPC converged on {ok.sum()}")
    for label, mask in (
        (f"transient t < {args.transient_s:g} s", t < args.transient_s),
        (f"steady t >= {args.steady_from_s:g} s", t >= args.steady_from_s),
    ):
        print(
            f"  {label:22s} first control |dalpha| median {np.median(d_alpha[mask]):.5f} "
            f"max {d_alpha[mask].max():.5f} deg, |dthrottle| median "
            f"{np.median(d_thr[mask]):.6f} max {d_thr[mask].max():.6f}; "
            f"J_tmpsp / J_opt median {np.median(ratio[mask]):.3f} max {ratio[mask].max():.3f}"
        )
    first = t < args.transient_s
    print("  first windows J_tmpsp / J_opt: " + ", ".join(f"{x:.2f}" for x in ratio[first]))
    t_tm = np.array([r[5] for r in rows]) * 1e3
    t_nm = np.array([r[6] for r in rows]) * 1e3
    print(
        f"  window solve time, same windows: T-MPSP median {np.median(t_tm):.2f} ms, "
        f"NMPC median {np.median(t_nm):.2f} ms ({np.median(t_nm) / np.median(t_tm):.1f}x)"
    )


if __name__ == "__main__":
    main()
