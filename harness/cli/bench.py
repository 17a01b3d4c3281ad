"""``harness bench SCENARIO``: time each law on a scenario, as ratios against tmpsp_classic."""

from __future__ import annotations

import argparse

from harness.cli.options import METHODS, QUIET, SCENARIO, int_at_least, methods_arg
from harness.cli.warmup import compile_first

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness bench SCENARIO [--repeat N]``."""
    parser = subparsers.add_parser(
        "bench",
        parents=[SCENARIO, METHODS, QUIET],
        help="time each law on a scenario",
        description="Fly each method REPEAT times in this process and print the median and p95 "
        "guidance step and the whole-run wall time, as ratios against tmpsp_classic. The "
        "kernels are compiled (or loaded) before the first timed run.",
    )
    parser.add_argument(
        "--repeat", type=int_at_least(1), default=3, help="runs per method (default 3)"
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Benchmark the laws; print absolute figures and ratios to tmpsp_classic."""
    import numpy as np

    from harness.run.single import prepare
    from harness.sim.closed_loop import run_method

    scenario, model, ref = prepare(args.scenario)
    methods = methods_arg(args.methods) or scenario.methods
    if "tmpsp_classic" not in methods:
        methods = ("tmpsp_classic", *methods)
    if "nmpc" in methods and "proposed" not in methods:  # nmpc is read against proposed
        methods = (*methods, "proposed")
    compile_first(scenario, model, ref, methods, quiet=args.quiet)
    rows, terminal = {}, {}
    for method in methods:
        steps, walls = [], []
        for _ in range(args.repeat):
            r = run_method(method, scenario, model, ref, np.random.default_rng(scenario.seed))
            steps.extend(r.step_ms)
            walls.append(r.wall_s)
        rows[method] = (np.median(steps), np.percentile(steps, 95), np.median(walls))
        terminal[method] = (r.status, r.terminal, r.q_max_pa / 1000.0)
    base = rows["tmpsp_classic"]
    print(f"{scenario.name}: {args.repeat} run(s) per method, ratios against tmpsp_classic")
    print(
        f"{'method':24s} {'step_med_ms':>11s} {'step_p95_ms':>11s} {'run_wall_s':>10s}"
        f" {'x med':>7s} {'x p95':>7s} {'x wall':>7s}"
        f" {'dh_m':>9s} {'dv_mps':>9s} {'dgamma_deg':>10s} {'q_max_kpa':>9s}"
    )
    for method, (med, p95, wall) in rows.items():
        status, t, q = terminal[method]
        acc = (
            f" {t['dh_m']:9.3f} {t['dv_mps']:9.3f} {t['dgamma_deg']:10.4f} {q:9.2f}"
            if status == "ok"
            else f" {'failed':>9s}"
        )
        print(
            f"{method:24s} {med:11.3f} {p95:11.3f} {wall:10.3f} "
            f"{med / base[0]:7.2f} {p95 / base[1]:7.2f} {wall / base[2]:7.2f}" + acc
        )
    if "nmpc" in rows:
        (nm, np95, _), (pm, pp95, _) = rows["nmpc"], rows["proposed"]
        print(
            f"\nnmpc (IPOPT to convergence) vs proposed (T-MPSP), same process: "
            f"median step {nm:.2f} vs {pm:.2f} ms ({nm / pm:.1f}x), "
            f"p95 {np95:.2f} vs {pp95:.2f} ms ({np95 / pp95:.1f}x)"
        )
    return 0
