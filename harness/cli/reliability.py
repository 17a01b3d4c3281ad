"""``harness reliability SCENARIO``: P(fail) by subset simulation or importance sampling.

The study is :func:`harness.studies.reliability.run_reliability`. Registered in
:data:`harness.cli.app.SUBCOMMANDS` as ``add_reliability_parser``, following the pattern
:mod:`harness.cli.app` describes. Exit codes: 0 the study gave an estimate (and, with
``--max-p-fail P``, the upper bound of its confidence interval is <= P); 1 it gave none (the
budget ran out first) or the bound exceeds P; 2 bad input.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from harness.cli.options import (
    EXIT_INTERRUPTED,
    _add_report_flag,
    _error,
    _methods_arg,
    _report_if_asked,
    _resolve_out,
    safe_folder_name,
)
from harness.errors import HarnessError

__all__ = ["add_reliability_parser", "cmd_reliability"]


def add_reliability_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness reliability SCENARIO [--method subset|is] [--budget N] ...``."""
    parser = subparsers.add_parser(
        "reliability",
        help="P(fail) over the [campaign.dispersions] distribution: subset simulation or IS",
        description="Estimate the probability that the law under test fails its requirement "
        "set when the [campaign.dispersions] are random inputs of those distributions, by "
        "subset simulation or adaptive importance sampling (OpenTURNS), each evaluation a "
        "run of the study engine. Write DIR/reliability.json (estimate, CoV, confidence "
        "interval, levels or proposal) and each failing case as a runnable scenario in "
        "DIR/failing/. Exit 0: an estimate (within --max-p-fail by its upper bound, if "
        "given); 1: none, or above --max-p-fail; 2: bad input.",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument(
        "--method", choices=("subset", "is"), default="subset", help="estimator (default subset)"
    )
    parser.add_argument("--budget", type=int, default=1000, help="most runs (default 1000)")
    parser.add_argument(
        "--samples-per-level",
        type=int,
        metavar="N",
        help="points per level (subset) or iteration (is); default budget/6 (subset), /5 (is)",
    )
    parser.add_argument(
        "--conditional-probability",
        type=float,
        default=0.1,
        metavar="P0",
        help="subset simulation's level probability p0 (default 0.1; 1/p0 an integer)",
    )
    parser.add_argument(
        "--requirement",
        metavar="ID[,ID]",
        help="fail = these requirements only (least robustness over them); default every "
        "fail-severity requirement",
    )
    parser.add_argument("--methods", metavar="M", help="the one guidance method to test")
    parser.add_argument("--seed", type=int, help="estimator and noise seed ([campaign] seed)")
    parser.add_argument(
        "--from-falsify",
        metavar="DIR",
        help="start importance sampling from the failing points of a falsify study",
    )
    parser.add_argument(
        "--max-p-fail",
        type=float,
        metavar="P",
        help="exit 1 unless the upper confidence bound of P(fail) is <= P",
    )
    parser.add_argument(
        "--out", metavar="DIR", help="study directory (default: results/<scenario>_reliability)"
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue the study in DIR (finished runs kept)"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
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
    parser.set_defaults(func=cmd_reliability)
    return parser


def _ids(value: str | None) -> list[str] | None:
    if value is None:
        return None
    ids = [v.strip() for v in value.split(",")]
    if not all(ids):
        raise HarnessError(f"--requirement: an empty id in {value!r}")
    return ids


def cmd_reliability(args: argparse.Namespace) -> int:
    """Run a reliability study; print the estimate. Exit codes in the module docstring."""
    from tqdm import tqdm

    from harness.config.scenario import load_scenario
    from harness.run.options import ExecutionOptions
    from harness.studies.reliability import (
        RELIABILITY_FILE,
        exit_code,
        format_reliability,
        run_reliability,
    )

    if args.budget < 1:
        raise HarnessError(f"--budget: expected an integer >= 1, got {args.budget}")
    if args.seed is not None and args.seed < 0:
        raise HarnessError(f"--seed: expected an integer >= 0, got {args.seed}")
    p = args.max_p_fail
    if p is not None and not (math.isfinite(p) and 0.0 < p < 1.0):
        raise HarnessError(f"--max-p-fail: expected a probability in (0, 1), got {p}")
    methods = _methods_arg(args.methods)
    if methods is not None and len(methods) != 1:
        raise HarnessError(f"--methods: reliability tests one method, got {len(methods)}")
    ids = _ids(args.requirement)
    options = dict(executor=args.executor, workers=args.workers, scheduler=args.scheduler)
    ExecutionOptions(**options)  # bad executor flags: exit 2 before anything is loaded
    scenario = load_scenario(args.scenario)
    if args.out is not None:
        _resolve_out(args.out)
    out = (
        Path(args.out)
        if args.out
        else Path("results") / f"{safe_folder_name(scenario.name)}_reliability"
    )
    bar = tqdm(desc=f"{scenario.name} reliability", unit="run", disable=args.quiet, leave=False)
    flown = [0]

    def progress(n_run: int, n_failed: int) -> None:
        flown[0] = n_run
        bar.update(n_run - bar.n)
        bar.set_postfix_str(f"failed {n_failed}", refresh=False)

    tic = time.perf_counter()
    try:
        doc = run_reliability(
            scenario,
            out,
            method=args.method,
            budget=args.budget,
            requirements=ids,
            law=methods[0] if methods else None,
            seed=args.seed,
            samples_per_level=args.samples_per_level,
            conditional_probability=args.conditional_probability,
            from_falsify=args.from_falsify,
            options=ExecutionOptions(**options, resume=args.resume, progress=progress),
        )
    except KeyboardInterrupt:
        bar.close()
        _error(
            f"interrupted; the finished runs are in {out}/manifest.jsonl, run again with --resume"
        )
        raise SystemExit(EXIT_INTERRUPTED) from None
    bar.close()
    print(f"{flown[0]} runs flown in {time.perf_counter() - tic:.1f} s ({args.executor})")
    print(format_reliability(doc, p))
    print(f"\nresults: {out}/{RELIABILITY_FILE}" + (f", {out}/worst.toml" if doc["worst"] else ""))
    _report_if_asked(args, out)
    return exit_code(doc, p)
