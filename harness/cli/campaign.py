"""The campaign subcommands of the CLI: ``harness campaign``, ``case`` and ``check``.

Each is registered in :data:`harness.cli.app.SUBCOMMANDS`, following the pattern
:mod:`harness.cli.app`
describes.
"""

from __future__ import annotations

import argparse
import signal
from pathlib import Path

from harness.cli.options import (
    EXIT_INTERRUPTED,
    _add_report_flag,
    _error,
    _methods_arg,
    _one_kind,
    _out_dir,
    _report_if_asked,
)
from harness.errors import HarnessError

__all__ = [
    "add_campaign_parser",
    "add_case_parser",
    "add_check_parser",
    "cmd_campaign",
    "cmd_case",
    "cmd_check",
]


# --------------------------------------------------------------------------------------------
# campaign
# --------------------------------------------------------------------------------------------


MAX_CASES_TEXT = "100000 cases; a warning above 10000"


def _samples_arg(text: str) -> int:
    """``--samples``: an integer, also written as ``1e4``."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not value.is_integer():
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
    return int(value)


class _StopOnSigterm:
    """While active, SIGTERM raises KeyboardInterrupt in the main thread, like Ctrl-C.

    So ``kill PID`` stops a campaign's workers and keeps its finished cases exactly as Ctrl-C
    does (the executors terminate their workers on KeyboardInterrupt).
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self._old = None
        try:
            self._old = signal.signal(signal.SIGTERM, self._handle)
        except ValueError:  # not the main thread (an embedding application): leave it alone
            self._old = None

    def _handle(self, signum: int, frame: object) -> None:
        self.signum = signum
        raise KeyboardInterrupt

    def what(self) -> str:
        return "terminated (SIGTERM)" if self.signum == signal.SIGTERM else "interrupted"

    def exit_code(self) -> int:
        return 128 + self.signum if self.signum else EXIT_INTERRUPTED

    def restore(self) -> None:
        if self._old is not None:
            signal.signal(signal.SIGTERM, self._old)
            self._old = None


def _finished_cases(out: Path) -> int:
    try:
        with open(out / "manifest.jsonl", "rb") as fh:
            return sum(1 for line in fh if line.endswith(b"\n"))
    except OSError:
        return 0


def _interrupted_state(out: Path) -> str:
    """What an interrupted campaign left behind, truthfully."""
    manifest = out / "manifest.jsonl"
    n = _finished_cases(out)
    if n == 0:
        return "no case had finished, nothing to resume; run the same command again to start"
    return (
        f"{n} finished case{'s' if n != 1 else ''} kept in {manifest}; run again with --resume "
        "to complete the campaign"
    )


def add_campaign_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness campaign SCENARIO [--samples N] [--workers N] [--executor E] ...``."""
    parser = subparsers.add_parser(
        "campaign",
        help="run a Monte Carlo campaign of a scenario's [campaign] dispersions",
        description="Draw the case table of the scenario's [campaign] table, fly every method "
        "on every case and write DIR/cases.csv, manifest.jsonl (as each case ends), "
        "results.csv and summary.json. Exit code 0 when every case finished, 1 when a case "
        "failed (recorded with its reason; the others still run) for a method whose "
        "[expect] is not any.",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument(
        "--samples",
        type=_samples_arg,
        help=f"number of cases (overrides [campaign]; at most {MAX_CASES_TEXT})",
    )
    parser.add_argument(
        "--executor",
        choices=("serial", "process", "dask"),
        default="process",
        help="where cases run (default: process, one worker per core)",
    )
    parser.add_argument("--workers", type=int, help="worker processes (default: one per core)")
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", help="dask scheduler, e.g. tcp://10.0.0.5:8786"
    )
    parser.add_argument(
        "--batch",
        type=int,
        metavar="N",
        help="cases per executor task (default: sized to about 1 s of flying per task)",
    )
    parser.add_argument("--methods", metavar="A,B", help="comma-separated subset of methods")
    parser.add_argument(
        "--out", metavar="DIR", help="campaign directory (default: results/<scenario name>)"
    )
    parser.add_argument(
        "--resume", action="store_true", help="run only the cases missing from DIR's manifest"
    )
    parser.add_argument(
        "--overwrite", action="store_true", help="discard a campaign already in DIR"
    )
    parser.add_argument(
        "--save-histories", action="store_true", help="write DIR/histories/case_*_<method>.csv"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_report_flag(parser)
    parser.set_defaults(func=cmd_campaign)
    return parser


def cmd_campaign(args: argparse.Namespace) -> int:
    """Run a campaign; 0 if every case finished, 1 if any failed."""
    from harness.run.executors import warm_up

    # First: the workers' preload runs while the rest is imported and the scenario is checked.
    warm_up(args.executor)
    from tqdm import tqdm

    from harness.config.dispersions import MAX_CASES
    from harness.config.scenario import load_scenario
    from harness.run.campaign import discard_empty, format_campaign, run_campaign
    from harness.run.executors import ExecutorError
    from harness.run.options import ExecutionOptions, process_started_s
    from harness.run.preflight import preflight

    if args.samples is not None and not 1 <= args.samples <= MAX_CASES:
        raise HarnessError(
            f"--samples: expected an integer in [1, {MAX_CASES}], got {args.samples}"
        )
    if args.resume and args.overwrite:
        raise HarnessError("--resume and --overwrite: give one (continue, or start again)")
    methods = _methods_arg(args.methods)
    scenario = load_scenario(args.scenario)
    preflight(scenario)  # a bad reference or aircraft is one line here, not a failure per case
    out = _out_dir(args.out, scenario.name)
    _one_kind(out, "campaign", args.overwrite)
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
    stop = _StopOnSigterm()
    try:
        summary = run_campaign(
            scenario,
            out,
            samples=args.samples,
            methods=methods,
            options=ExecutionOptions(
                executor=args.executor,
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                progress=progress,
                batch=args.batch,
                started_s=process_started_s(),
            ),
            overwrite=args.overwrite,
            save_histories=args.save_histories,
        )
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        _error(f"{stop.what()}; {_interrupted_state(out)}")
        return stop.exit_code()
    except ExecutorError:
        if bar is not None:
            bar.close()
        # No executor (an unreachable --scheduler) and no case finished: leave nothing behind.
        if created and _finished_cases(out) == 0:
            discard_empty(out)
        raise
    finally:
        stop.restore()
    if bar is not None:
        bar.close()
    print(format_campaign(summary))
    print(f"\nresults: {out}/summary.json, {out}/results.csv")
    _report_if_asked(args, out)
    # A failed case of an `any` method (flown for comparison) does not fail the campaign.
    failed = {
        name: m["n_failed"]
        for name, m in summary["methods"].items()
        if m["n_failed"] and scenario.expect.of(name) != "any"
    }
    for name, n in failed.items():
        _error(f"{name}: {n} failed case{'s' if n != 1 else ''} (see results.csv, reason)")
    return 1 if failed else 0


def add_case_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness case DIR CASE_ID [--out FILE]``."""
    parser = subparsers.add_parser(
        "case",
        help="write one case of a campaign as a scenario that `harness run` reproduces",
        description="Write case CASE_ID of the campaign in DIR as a scenario TOML file: the "
        "stored base scenario with the case's drawn values and seed, and the campaign's "
        "methods. `harness run FILE` flies it exactly as the campaign did.",
    )
    parser.add_argument("campaign", metavar="DIR", help="a campaign directory")
    parser.add_argument("case_id", metavar="CASE_ID", type=int, help="the case (cases.csv)")
    parser.add_argument("--out", metavar="FILE", help="output file (default: DIR/case_<id>.toml)")
    parser.set_defaults(func=cmd_case)
    return parser


def cmd_case(args: argparse.Namespace) -> int:
    """Write the case's scenario; print its path."""
    from harness.run.case import write_case

    print(f"scenario: {write_case(args.campaign, args.case_id, args.out)}")
    return 0


# --------------------------------------------------------------------------------------------
# check
# --------------------------------------------------------------------------------------------


def add_check_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness check RESULTS_DIR [--bounds FILE] [--methods A,B] [--json] [-P/-C]``.

    ``-P/-C``: ``--probability P --confidence C``, a probabilistic requirement.
    """
    parser = subparsers.add_parser(
        "check",
        help="pass/fail of a run or campaign against its bounds (for CI)",
        description="Check every method (every case of a campaign) against the terminal "
        "tolerances, the q limit and the control bounds: the scenario's [bounds] stored in "
        "the result, or FILE's [bounds]. Exit code 0 when every method meets its expectation "
        "(the scenario's [expect]: within, outside or any), 1 when one does not or a judged "
        "number is missing, 2 on bad input. With --probability P and --confidence C a method "
        "passes when the Clopper-Pearson upper bound on its failure probability at "
        "confidence C is at most 1 - P, instead of when every case passes.",
    )
    parser.add_argument("results", metavar="RESULTS_DIR", help="a run or campaign directory")
    parser.add_argument(
        "--bounds", metavar="FILE", help="TOML file whose [bounds] replace the stored ones"
    )
    parser.add_argument("--methods", metavar="A,B", help="check only these methods")
    parser.add_argument(
        "--json", action="store_true", help="print the verdict as JSON on stdout (no table)"
    )
    parser.add_argument(
        "--probability",
        type=float,
        metavar="P",
        help="required fraction of cases within the bounds, in (0, 1) (e.g. 0.99)",
    )
    parser.add_argument(
        "--confidence",
        type=float,
        metavar="C",
        help="confidence level of the requirement, in (0, 1) (default 0.95 with --probability)",
    )
    parser.set_defaults(func=cmd_check)
    return parser


def cmd_check(args: argparse.Namespace) -> int:
    """Print the pass/fail table; 0 if everything passes, 1 otherwise."""
    import json

    from harness.config.scenario import load_bounds
    from harness.results.gate import check_results, format_check, gate_messages, verdict_json

    probability, confidence = args.probability, args.confidence
    if confidence is not None and probability is None:
        raise HarnessError("--confidence: needs --probability (the requirement it qualifies)")
    if probability is not None and confidence is None:
        confidence = 0.95
    for name, level in (("--probability", probability), ("--confidence", confidence)):
        if level is not None and not 0.0 < level < 1.0:
            raise HarnessError(f"{name}: expected a number in (0, 1), got {level:g}")
    bounds, checks, summary = check_results(
        args.results,
        None if args.bounds is None else load_bounds(args.bounds),
        _methods_arg(args.methods),
        probability=probability,
        confidence=confidence,
    )
    source = args.bounds or "summary.json"
    campaign = summary.get("kind") == "campaign"
    if args.json:
        print(json.dumps(verdict_json(bounds, checks, source, campaign), indent=2))
    else:
        print(format_check(bounds, checks, source, campaign))
        for line in gate_messages(checks, campaign):
            _error(f"gate: {line}")
    return 0 if all(c.meets for c in checks) else 1
