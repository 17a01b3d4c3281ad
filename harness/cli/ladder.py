"""``harness ladder SCENARIO``: the fidelity ladder (:mod:`harness.studies.ladder`).

Registered in :data:`harness.cli.app.SUBCOMMANDS` as ``add_ladder_parser``, following the
pattern :mod:`harness.cli.app` describes.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from harness.cli.options import (
    EXIT_INTERRUPTED,
    _error,
    _methods_arg,
    _print_written,
    _resolve_out,
    safe_folder_name,
)
from harness.errors import HarnessError

__all__ = ["add_ladder_parser", "cmd_ladder"]


def add_ladder_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness ladder SCENARIO [--methods a,b] [--seeds N] [--out DIR] ...``."""
    parser = subparsers.add_parser(
        "ladder",
        help="fidelity ladder: what each step from the paper's plant to the scenario costs",
        description="Fly the same laws, reference and noise seeds on a ladder of plants, from "
        "the point mass with the four deviations to the scenario as written, each step adding "
        "one group of the scenario's [plant], [mismatch] and [sensors] settings; and the "
        "full scenario with each group taken out. Write DIR/ladder.json (the error budget: "
        "the increments from step to step) and print the table.",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument("--methods", metavar="A,B", help="comma-separated subset of methods")
    parser.add_argument(
        "--seeds", type=int, default=1, help="noise seeds per step (default 1: the scenario's)"
    )
    parser.add_argument(
        "--out", metavar="DIR", help="study directory (default: results/<scenario name>_ladder)"
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue the study in DIR (finished runs kept)"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument(
        "--no-remove-one",
        dest="remove_one",
        action="store_false",
        help="skip the remove-one view (the full scenario with one group taken out)",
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
    parser.add_argument(
        "--report",
        nargs="?",
        const="html,pdf",
        metavar="F,G",
        help="build DIR/report.<format> at the end: html, pdf or html,pdf (default both)",
    )
    parser.set_defaults(func=cmd_ladder)
    return parser


def cmd_ladder(args: argparse.Namespace) -> int:
    """Run the ladder; print its table. 0 when it finished (a study reports, it does not gate)."""
    from tqdm import tqdm

    from harness.config.scenario import load_scenario
    from harness.studies.ladder import LADDER_FILE, format_ladder, run_ladder

    if args.seeds < 1:
        raise HarnessError(f"--seeds: expected an integer >= 1, got {args.seeds}")
    if args.workers is not None and args.workers < 1:
        raise HarnessError(f"--workers: expected an integer >= 1, got {args.workers}")
    formats = None
    if args.report is not None:
        from reports.build import parse_formats

        formats = parse_formats(args.report or None)
    methods = _methods_arg(args.methods)
    scenario = load_scenario(args.scenario)
    if args.out is not None:
        _resolve_out(args.out)
    out = (
        Path(args.out)
        if args.out
        else Path("results") / f"{safe_folder_name(scenario.name)}_ladder"
    )
    bar = tqdm(desc=f"{scenario.name} ladder", unit="run", disable=args.quiet, leave=False)
    flown = [0]

    def progress(n_run: int, n_failed: int) -> None:
        flown[0] = n_run
        bar.update(n_run - bar.n)
        bar.set_postfix_str(f"failed {n_failed}", refresh=False)

    tic = time.perf_counter()
    try:
        doc = run_ladder(
            scenario,
            out,
            methods=methods,
            seeds=args.seeds,
            remove_one=args.remove_one,
            executor=args.executor,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=args.resume,
            progress=progress,
        )
    except KeyboardInterrupt:
        bar.close()
        _error(
            f"interrupted; the finished runs are in {out}/manifest.jsonl, run again with --resume"
        )
        raise SystemExit(EXIT_INTERRUPTED) from None
    bar.close()
    print(f"{flown[0]} runs flown in {time.perf_counter() - tic:.1f} s ({args.executor})")
    print(format_ladder(doc))
    print(f"\nresults: {out}/{LADDER_FILE}")
    if formats is not None:
        from reports.build import write_report

        _print_written(write_report([out], formats=formats))
    return 0
