"""The verification-study subcommands of the CLI: ``harness margin``, ``falsify``, ``sensitivity``.

Each is registered in :data:`harness.cli.app.SUBCOMMANDS`, following the pattern
:mod:`harness.cli.app`
describes.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

from harness.cli.options import (
    EXIT_INTERRUPTED,
    _add_report_flag,
    _error,
    _methods_arg,
    _report_if_asked,
)
from harness.errors import HarnessError

__all__ = [
    "add_falsify_parser",
    "add_margin_parser",
    "add_sensitivity_parser",
    "cmd_falsify",
    "cmd_margin",
    "cmd_sensitivity",
]


# --------------------------------------------------------------------------------------------
# margin, falsify, sensitivity: the verification studies (harness/studies/margin.py, falsify.py,
# sensitivity.py on harness/studies/engine.py)
# --------------------------------------------------------------------------------------------


def _add_study_args(parser: argparse.ArgumentParser, what: str) -> None:
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument(
        "--out", metavar="DIR", help=f"study directory (default: results/<scenario name>_{what})"
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue the study in DIR (finished runs kept)"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument(
        "--clip",
        action="store_true",
        help="cut a box or axis reaching values the scenario refuses to the values it accepts",
    )
    parser.add_argument(
        "--executor",
        choices=("serial", "process", "dask"),
        default="process",
        help="where runs go (default: process, one worker per core)",
    )
    parser.add_argument("--workers", type=int, help="worker processes (default: one per core)")
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", help="dask scheduler, e.g. tcp://10.0.0.5:8786"
    )
    _add_report_flag(parser)


def _run_study(args: argparse.Namespace, what: str, run: Callable) -> tuple[object, dict]:
    """Load the scenario, run the study with a progress bar; (out dir, its JSON document)."""
    import sys
    from pathlib import Path

    from tqdm import tqdm

    from harness.config.scenario import load_scenario
    from harness.run.options import ExecutionOptions

    scenario = load_scenario(args.scenario)
    out = Path(args.out) if args.out else Path("results") / f"{scenario.name}_{what}"
    bar = tqdm(desc=f"{scenario.name} {what}", unit="run", disable=args.quiet, leave=False)

    flown = [0]  # a disabled (--quiet) bar does not count

    def progress(n_run: int, n_failed: int) -> None:
        flown[0] = n_run
        bar.update(n_run - bar.n)
        bar.set_postfix_str(f"failed {n_failed}", refresh=False)

    import time

    tic = time.perf_counter()
    try:
        doc = run(
            scenario,
            out,
            options=ExecutionOptions(
                executor=args.executor,
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                progress=progress,
            ),
            clip=args.clip,
            announce=lambda line: bar.write(line, file=sys.stderr),
        )
    except KeyboardInterrupt:
        bar.close()
        _error(
            f"interrupted; the finished runs are in {out}/manifest.jsonl, run again with --resume"
        )
        raise SystemExit(EXIT_INTERRUPTED) from None
    bar.close()
    print(f"{flown[0]} runs flown in {time.perf_counter() - tic:.1f} s ({args.executor})")
    return out, doc


def _positive(flag: str, value: int | None, least: int = 1) -> None:
    if value is not None and value < least:
        raise HarnessError(f"{flag}: expected an integer >= {least}, got {value}")


def add_margin_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness margin SCENARIO [--methods a,b] [--seeds N] ...``."""
    parser = subparsers.add_parser(
        "margin",
        help="how far each [margin] axis can go before a method fails Table 1",
        description="For each axis of the scenario's [margin] table and each method, find by "
        "bracketing and bisection the first value at which the method fails Table 1 in at "
        "least one of N noise seeds; write DIR/margin.json and DIR/margin.txt.",
    )
    _add_study_args(parser, "margin")
    parser.add_argument("--methods", metavar="A,B", help="comma-separated subset of methods")
    parser.add_argument("--seeds", type=int, default=3, help="noise seeds per value (default 3)")
    parser.set_defaults(func=cmd_margin)
    return parser


def cmd_margin(args: argparse.Namespace) -> int:
    """Run a margin study; print the margin table."""
    from functools import partial

    from harness.studies.margin import format_margin, run_margin

    _positive("--seeds", args.seeds)
    methods = _methods_arg(args.methods)
    out, doc = _run_study(args, "margin", partial(run_margin, methods=methods, seeds=args.seeds))
    print(format_margin(doc))
    print(f"\nresults: {out}/margin.json")
    _report_if_asked(args, out)
    return 0


def add_falsify_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness falsify SCENARIO [--methods m] [--budget N] [--optimizer cma|de] ...``."""
    parser = subparsers.add_parser(
        "falsify",
        help="search the [campaign.dispersions] box for the case of lowest robustness",
        description="Minimise a method's Table 1 robustness over the dispersion box with "
        "CMA-ES or differential evolution within a budget of runs; write DIR/falsify.json and "
        "DIR/worst.toml (a scenario `harness run` flies to the same robustness).",
    )
    _add_study_args(parser, "falsify")
    parser.add_argument("--methods", metavar="M", help="the one method to falsify")
    parser.add_argument("--budget", type=int, default=200, help="runs (default 200)")
    parser.add_argument(
        "--optimizer", choices=("cma", "de"), default="cma", help="CMA-ES (default) or DE"
    )
    parser.add_argument("--seed", type=int, help="optimiser and noise seed ([campaign] seed)")
    parser.add_argument(
        "--lhs-baseline",
        action="store_true",
        help="also fly the LHS campaign of BUDGET cases and compare its worst case",
    )
    parser.set_defaults(func=cmd_falsify)
    return parser


def cmd_falsify(args: argparse.Namespace) -> int:
    """Run a falsification; print the worst case found."""
    from functools import partial

    from harness.studies.falsify import format_falsify, run_falsify

    _positive("--budget", args.budget, 2)
    _positive("--seed", args.seed, 0)
    methods = _methods_arg(args.methods)
    if methods is not None and len(methods) != 1:
        raise HarnessError(f"--methods: falsify takes one method, got {len(methods)}")
    run = partial(
        run_falsify,
        method=methods[0] if methods else None,
        budget=args.budget,
        optimizer=args.optimizer,
        seed=args.seed,
        lhs_baseline=args.lhs_baseline,
    )
    from harness.studies.engine import study_exit_code

    out, doc = _run_study(args, "falsify", run)
    print(format_falsify(doc))
    print(f"\nresults: {out}/falsify.json, {out}/worst.toml")
    _report_if_asked(args, out)
    return study_exit_code(doc)


def add_sensitivity_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness sensitivity SCENARIO [--method morris|sobol] [--samples N] ...``."""
    parser = subparsers.add_parser(
        "sensitivity",
        help="global sensitivity of the terminal errors, q_max and robustness to each key",
        description="Morris or Sobol' indices (SALib) of |dh|, |dv|, |dgamma|, q_max and "
        "robustness to each key of the [campaign.dispersions] box; write "
        "DIR/sensitivity.json.",
    )
    _add_study_args(parser, "sensitivity")
    parser.add_argument(
        "--method", choices=("morris", "sobol"), default="morris", help="default morris"
    )
    parser.add_argument(
        "--samples", type=int, help="Morris trajectories (10) or Saltelli base points (64)"
    )
    parser.add_argument("--methods", metavar="M", help="the one guidance method to fly")
    parser.set_defaults(func=cmd_sensitivity)
    return parser


def cmd_sensitivity(args: argparse.Namespace) -> int:
    """Run a sensitivity study; print the ranked keys per output."""
    from functools import partial

    from harness.studies.sensitivity import format_sensitivity, run_sensitivity

    _positive("--samples", args.samples, 2)
    methods = _methods_arg(args.methods)
    if methods is not None and len(methods) != 1:
        raise HarnessError(f"--methods: sensitivity flies one method, got {len(methods)}")
    run = partial(
        run_sensitivity,
        method=args.method,
        samples=args.samples,
        guidance_method=methods[0] if methods else None,
    )
    out, doc = _run_study(args, "sensitivity", run)
    print(format_sensitivity(doc))
    print(f"\nresults: {out}/sensitivity.json")
    _report_if_asked(args, out)
    return 0
