"""``harness run SCENARIO``: fly every method of a scenario and compare them (Table 2 analogue)."""

from __future__ import annotations

import argparse
import logging

from harness.cli.options import (
    METHODS,
    OVERWRITE,
    QUIET,
    REPORT,
    SCENARIO,
    STRICT,
    add_out,
    gate_exit,
    methods_arg,
)
from harness.cli.output import locked, output_dir
from harness.cli.report import report_if_asked
from harness.cli.warmup import compile_first
from harness.errors import HarnessError

__all__ = ["add_parser", "run"]

_LOG = logging.getLogger("harness.cli.app")


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness run SCENARIO [--out DIR] [--methods a,b]``."""
    parser = subparsers.add_parser(
        "run",
        parents=[SCENARIO, METHODS, STRICT, OVERWRITE, QUIET, REPORT],
        help="fly every method of a scenario and compare them",
        description="Fly each method closed-loop, print the comparison table (the paper's "
        "Table 2 analogue) and write DIR/summary.json plus one time-history CSV per method. "
        "Exit code 0 when every method meets its [expect] (within, outside or any; default "
        "within), 1 when one does not. A first run on a new install compiles the numerical "
        "core first (announced; recorded as compile_s, not in wall_s).",
    )
    add_out(parser, "results/<scenario name>")
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run a scenario; 0 if every method meets its expectation, 1 if one does not."""
    from tqdm import tqdm

    from harness.run.single import format_table, prepare, run_and_store

    methods = methods_arg(args.methods)
    scenario, model, ref = prepare(args.scenario)
    out = output_dir(args.out, scenario.name, "run", overwrite=args.overwrite)
    todo = methods or scenario.methods
    with locked(out):
        compile_s = compile_first(scenario, model, ref, todo, quiet=args.quiet)
        bar = tqdm(
            total=len(todo), desc=scenario.name, unit="method", disable=args.quiet, leave=False
        )

        def done(result) -> None:
            _LOG.info("%s: %s in %.2f s", result.method, result.status, result.wall_s)
            bar.set_postfix_str(f"{result.method}: {result.status}")
            bar.update()

        try:
            summary = run_and_store(
                scenario, model, ref, out, todo, on_done=done, compile_s=compile_s
            )
        except OSError as exc:
            raise HarnessError(f"--out {out}: cannot write the results: {exc}") from None
        finally:
            bar.close()
    print(format_table(summary))
    print(f"\nresults: {out}/summary.json")
    report_if_asked(args, out)
    return gate_exit(out, strict=args.strict)
