"""``harness campaign SCENARIO``: a Monte Carlo campaign of the scenario's ``[campaign]`` table."""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.cli.options import (
    EXECUTION,
    EXIT_INTERRUPTED,
    METHODS,
    OVERWRITE,
    QUIET,
    REPORT,
    RESUME,
    SCENARIO,
    STRICT,
    add_out,
    execution_options,
    gate_exit,
    int_at_least,
    methods_arg,
    print_error,
    samples_arg,
)
from harness.cli.output import current_stop, locked, output_dir
from harness.cli.report import report_if_asked
from harness.errors import HarnessError

__all__ = [
    "MAX_CASES_TEXT",
    "add_parser",
    "finished_cases",
    "interrupted",
    "interrupted_state",
    "run",
]

MAX_CASES_TEXT = "100000 cases; a warning above 10000"


def finished_cases(out: Path) -> int:
    """Complete lines of ``out/manifest.jsonl`` (0 when there is none)."""
    try:
        with open(out / "manifest.jsonl", "rb") as fh:
            return sum(1 for line in fh if line.endswith(b"\n"))
    except OSError:
        return 0


def interrupted_state(out: Path, unit: str = "case", whole: str = "campaign") -> str:
    """What an interrupted campaign (or study: `unit` "run", `whole` "study") left, truthfully."""
    manifest = out / "manifest.jsonl"
    n = finished_cases(out)
    if n == 0:
        return f"no {unit} had finished, nothing to resume; run the same command again to start"
    return (
        f"{n} finished {unit}{'s' if n != 1 else ''} kept in {manifest}; run again with "
        f"--resume to complete the {whole}"
    )


def interrupted(out: Path, unit: str = "case", whole: str = "campaign") -> int:
    """Print the interrupt line (Ctrl-C or SIGTERM) with what is kept; the exit code."""
    stop = current_stop()
    what = stop.what() if stop is not None else "interrupted"
    print_error(f"{what}; {interrupted_state(out, unit, whole)}")
    return stop.exit_code() if stop is not None else EXIT_INTERRUPTED


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness campaign SCENARIO [--samples N] [--workers N] [--executor E] ...``."""
    parser = subparsers.add_parser(
        "campaign",
        parents=[SCENARIO, EXECUTION, METHODS, STRICT, RESUME, OVERWRITE, QUIET, REPORT],
        help="run a Monte Carlo campaign of a scenario's [campaign] dispersions",
        description="Draw the case table of the scenario's [campaign] table, fly every method "
        "on every case and write DIR/cases.csv, manifest.jsonl (as each case ends), "
        "results.csv and summary.json. Exit code 0 when every case finished, 1 when a case "
        "failed (recorded with its reason; the others still run) for a method whose "
        "[expect] is not any.",
    )
    parser.add_argument(
        "--samples",
        type=samples_arg,
        help=f"number of cases (overrides [campaign]; at most {MAX_CASES_TEXT})",
    )
    parser.add_argument(
        "--batch",
        type=int_at_least(1),
        metavar="N",
        help="cases per executor task (default: sized to about 1 s of flying per task)",
    )
    add_out(parser, "results/<scenario name>", "campaign directory")
    parser.add_argument(
        "--save-histories", action="store_true", help="write DIR/histories/case_*_<method>.csv"
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run a campaign; 0 if every method meets its expectation in every case, else 1."""
    from harness.run.executors import warm_up

    # First: the workers' preload runs while the rest is imported and the scenario is checked.
    warm_up(args.executor)
    from tqdm import tqdm

    from harness.cli.warmup import compile_once_for_workers
    from harness.config.dispersions import MAX_CASES
    from harness.config.scenario import load_scenario
    from harness.run.campaign import discard_empty, format_campaign, run_campaign
    from harness.run.executors import ExecutorError
    from harness.run.options import process_started_s
    from harness.run.preflight import preflight

    if args.samples is not None and not 1 <= args.samples <= MAX_CASES:
        raise HarnessError(
            f"--samples: expected an integer in [1, {MAX_CASES}], got {args.samples}"
        )
    if args.resume and args.overwrite:
        raise HarnessError("--resume and --overwrite: give one (continue, or start again)")
    methods = methods_arg(args.methods)
    scenario = load_scenario(args.scenario)
    ref = preflight(scenario)  # a bad reference or aircraft is one line here, not per case
    out = output_dir(args.out, scenario.name, "campaign", overwrite=args.overwrite)
    bar = None

    def progress(done: int, failed: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(
                total=total,
                initial=done,
                desc=scenario.name,
                unit="case",
                disable=args.quiet,
                dynamic_ncols=True,
            )
        else:
            bar.update(done - bar.n)
        bar.set_postfix_str(f"failed {failed}", refresh=False)

    created = not out.exists()
    with locked(out):
        # A cold cache compiles here once, not in every worker at once (they load it).
        compile_once_for_workers(scenario, ref, methods or scenario.methods, quiet=args.quiet)
        try:
            summary = run_campaign(
                scenario,
                out,
                samples=args.samples,
                methods=methods,
                options=execution_options(
                    args, progress, batch=args.batch, started_s=process_started_s()
                ),
                overwrite=args.overwrite,
                save_histories=args.save_histories,
            )
        except KeyboardInterrupt:
            return interrupted(out)
        except ExecutorError:
            # No executor (an unreachable --scheduler) and no case finished: leave nothing.
            if created and finished_cases(out) == 0:
                discard_empty(out)
            raise
        finally:
            if bar is not None:
                bar.close()
    print(format_campaign(summary))
    print(f"\nresults: {out}/summary.json, {out}/results.csv")
    report_if_asked(args, out)
    # The campaign's gate is check's: every case of a `within` law meets it, or exit 1.
    return gate_exit(out, strict=args.strict)
