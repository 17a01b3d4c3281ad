"""Command-line interface: ``harness <subcommand> ...`` (also ``python -m harness``).

Each subcommand is a pair of module-level functions::

    def add_<name>_parser(subparsers) -> argparse.ArgumentParser:
        parser = subparsers.add_parser("<name>", help="...")
        parser.add_argument(...)
        parser.set_defaults(func=cmd_<name>)
        return parser

    def cmd_<name>(args: argparse.Namespace) -> int:
        ...  # import heavy modules here, not at the top of this file
        return 0

and registering it is one line: append ``add_<name>_parser`` to :data:`SUBCOMMANDS`.

A :class:`~harness.errors.HarnessError` raised by a subcommand is printed as one line,
``error: <message>``, on stderr with exit code 2 and no traceback; the message itself starts
with the offending file (or the offending option). Ctrl-C exits with 130. Any other exception is a
bug and propagates with its traceback.
"""

from __future__ import annotations

import argparse
import logging
import re
import signal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from harness.errors import HarnessError
from harness.provenance import harness_version

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

_LOG = logging.getLogger(__name__)

#: Exit code for a user error (bad scenario, missing file, bad arguments), as argparse uses.
EXIT_USAGE = 2
#: Exit code after Ctrl-C.
EXIT_INTERRUPTED = 130


def _error(message: str) -> None:
    """Print one user-facing error line on stderr (newlines inside it become spaces)."""
    print(f"error: {' '.join(str(message).split())}", file=sys.stderr)


# --------------------------------------------------------------------------------------------
# Output paths (run, campaign, report): write only where asked
# --------------------------------------------------------------------------------------------

#: Pseudo file systems no result is ever written to.
_FORBIDDEN_ROOTS = (Path("/proc"), Path("/sys"), Path("/dev"))


def safe_folder_name(name: str) -> str:
    """A scenario name made safe as one folder name under ``results/``.

    Every character outside ``A-Z a-z 0-9 _ . -`` becomes ``_`` (so ``/`` makes no nested
    folder), and leading or trailing dots and underscores are stripped (so ``..`` climbs
    nowhere): ``"../../escape"`` -> ``"escape"``. An empty result is ``"scenario"``.
    """
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("._")
    return safe[:100] or "scenario"


def _resolve_out(value: str | Path, flag: str = "--out") -> Path:
    """Resolve an output path; refuse a symlink loop and the pseudo file systems."""
    try:
        resolved = Path(value).expanduser().resolve()
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop (Python < 3.13)
        raise HarnessError(f"{flag} {value}: cannot resolve the path: {exc}") from None
    for root in _FORBIDDEN_ROOTS:
        if resolved == root or resolved.is_relative_to(root):
            raise HarnessError(f"{flag} {value}: is under {root}, not a place for results")
    for parent in resolved.parents:
        if parent.exists() and not parent.is_dir():
            raise HarnessError(f"{flag} {value}: {parent} is a file, not a directory")
    return resolved


def _out_dir(value: str | None, scenario_name: str) -> Path:
    """The results directory of ``run``/``campaign``: ``--out`` checked, or the safe default."""
    if value is None:
        return Path("results") / safe_folder_name(scenario_name)
    resolved = _resolve_out(value)
    if resolved.exists() and not resolved.is_dir():
        raise HarnessError(f"--out {value}: is an existing file (--out names a directory)")
    return Path(value)


_CAMPAIGN_FILES = ("manifest.jsonl", "cases.csv", "campaign.json", "results.csv")


def _kind_in(out: Path) -> str | None:
    """The kind of result already in `out`: "run", "campaign", None (none) or "foreign" (a
    summary.json the harness did not write)."""
    import json

    if (out / "manifest.jsonl").is_file() or (out / "campaign.json").is_file():
        return "campaign"
    path = out / "summary.json"
    if not path.exists():
        return None
    try:
        summary = json.loads(path.read_text())
    except (OSError, ValueError, UnicodeDecodeError):
        return "foreign"
    if not isinstance(summary, dict) or "harness_version" not in summary:
        return "foreign"
    kind = summary.get("kind", "run")
    return kind if kind in ("run", "campaign") else "foreign"


def _one_kind(out: Path, kind: str, overwrite: bool) -> None:
    """Refuse to write a `kind` result over the other kind's, unless `overwrite`.

    With `overwrite` the other kind's files (all written by the harness) are removed, so the
    folder holds one kind.
    """
    other = _kind_in(out)
    if other == "foreign" and not overwrite:
        raise HarnessError(
            f"{out}/summary.json: exists and is not a harness summary; not overwriting it "
            "(use another --out, or --overwrite)"
        )
    if other in (None, "foreign", kind):
        return
    if not overwrite:
        raise HarnessError(
            f"{out}: holds a {other} result; a {kind} there would replace its summary.json; "
            "use another --out, or --overwrite"
        )
    _LOG.warning("%s: replacing a %s result (--overwrite)", out, other)
    if other == "campaign":
        for name in (*_CAMPAIGN_FILES, "summary.json"):
            (out / name).unlink(missing_ok=True)
    else:
        import json

        try:
            runs = json.loads((out / "summary.json").read_text()).get("runs") or []
        except (OSError, ValueError, AttributeError):
            runs = []
        for run in runs:
            method = run.get("method") if isinstance(run, dict) else None
            if isinstance(method, str) and safe_folder_name(method) == method:
                (out / f"{method}.csv").unlink(missing_ok=True)
        (out / "summary.json").unlink(missing_ok=True)


# --------------------------------------------------------------------------------------------
# validate
# --------------------------------------------------------------------------------------------


def add_validate_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness validate SCENARIO [SCENARIO ...]``."""
    parser = subparsers.add_parser(
        "validate",
        help="check scenario files",
        description="Load and validate scenario files; print 'ok: <path>' for each good one "
        "and one error line for each bad one (exit code 2 if any is bad).",
    )
    parser.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument(
        "--allow-missing-reference",
        action="store_true",
        help="do not require the [reference] file to exist (it is generated later)",
    )
    parser.set_defaults(func=cmd_validate)
    return parser


def cmd_validate(args: argparse.Namespace) -> int:
    """Validate each scenario file; return 0 if all are valid, else 2."""
    from harness.preflight import preflight
    from harness.scenario import load_scenario

    status = 0
    for path in args.scenarios:
        try:
            scenario = load_scenario(path, require_reference=not args.allow_missing_reference)
            # Everything `run` and `campaign` would refuse: the reference's content and
            # sidecar, the aircraft file, the case table's size and drawn values.
            preflight(scenario, reference=not args.allow_missing_reference, cases=True)
        except HarnessError as exc:
            _error(str(exc))
            status = EXIT_USAGE
        else:
            _LOG.info(
                "%s: valid (%s plant, methods %s)",
                path,
                scenario.plant.type,
                ", ".join(scenario.methods),
            )
            print(f"ok: {path}")
    return status


# --------------------------------------------------------------------------------------------
# run
# --------------------------------------------------------------------------------------------


def add_run_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness run SCENARIO [--out DIR] [--methods a,b]``."""
    parser = subparsers.add_parser(
        "run",
        help="fly every method of a scenario and compare them",
        description="Fly each method closed-loop, print the comparison table (the paper's "
        "Table 2 analogue) and write DIR/summary.json plus one time-history CSV per method. "
        "Exit code 0 when every method meets its [expect] (within, outside or any; default "
        "within), 1 when one does not.",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument(
        "--out", metavar="DIR", help="results directory (default: results/<scenario name>)"
    )
    parser.add_argument("--methods", metavar="A,B", help="comma-separated subset of methods")
    parser.add_argument(
        "--overwrite", action="store_true", help="replace a campaign result already in DIR"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_report_flag(parser)
    parser.set_defaults(func=cmd_run)
    return parser


def _methods_arg(value: str | None) -> tuple[str, ...] | None:
    if value is None:
        return None
    from harness.scenario import METHODS

    names = tuple(m.strip() for m in value.split(","))
    if not any(names):
        raise HarnessError(
            f"--methods: expected one or more of {', '.join(METHODS)}, got {value!r}"
        )
    if not all(names):
        raise HarnessError(f"--methods: an empty name in {value!r}")
    for name in names:
        if names.count(name) > 1:
            raise HarnessError(f"--methods: {name!r} is named twice")
        if name not in METHODS:
            import difflib

            close = difflib.get_close_matches(name, METHODS, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; one of {', '.join(METHODS)}"
            raise HarnessError(f"--methods: unknown method {name!r}{hint}")
    return names


def cmd_run(args: argparse.Namespace) -> int:
    """Run a scenario; 0 if every run finished, 1 if any failed."""

    from tqdm import tqdm

    from harness.study import format_table, prepare, run_and_store

    methods = _methods_arg(args.methods)
    scenario, model, ref = prepare(args.scenario)
    out = _out_dir(args.out, scenario.name)
    _one_kind(out, "run", args.overwrite)
    todo = methods or scenario.methods
    bar = tqdm(total=len(todo), desc=scenario.name, unit="method", disable=args.quiet, leave=False)

    def done(result) -> None:
        _LOG.info("%s: %s in %.2f s", result.method, result.status, result.wall_s)
        bar.set_postfix_str(f"{result.method}: {result.status}")
        bar.update()

    try:
        summary = run_and_store(scenario, model, ref, out, todo, on_done=done)
    except OSError as exc:
        raise HarnessError(f"--out {out}: cannot write the results: {exc}") from None
    bar.close()
    print(format_table(summary))
    print(f"\nresults: {out}/summary.json")
    _report_if_asked(args, out)
    return _gate_exit(summary["runs"])


def _gate_exit(runs: Sequence[dict]) -> int:
    """0 when every run meets its expectation; else 1, with one stderr line per miss."""
    missed = [r for r in runs if not r.get("meets_expectation", r.get("within_bounds"))]
    for r in missed:
        verdict = "PASS" if r.get("within_bounds") else "FAIL"
        why = f" ({r['status']}: {r['reason']})" if r.get("status") != "ok" else ""
        _error(f"gate: {r['method']}: expected {r.get('expect', 'within')}, got {verdict}{why}")
    return 1 if missed else 0


# --------------------------------------------------------------------------------------------
# reference
# --------------------------------------------------------------------------------------------


def add_reference_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness reference SCENARIO``."""
    parser = subparsers.add_parser(
        "reference",
        help="regenerate a scenario's reference trajectory",
        description="Optimise the reference ascent from the scenario's [reference.generator] "
        "settings and write it to the scenario's [reference] file (CSV + JSON sidecar).",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=cmd_reference)
    return parser


def cmd_reference(args: argparse.Namespace) -> int:
    """Generate and write the reference; print its key figures."""
    import math

    import numpy as np

    from guidance.reference import generate_reference
    from harness.reference_io import (
        check_reference_target,
        settings_from_config,
        write_reference,
    )
    from harness.scenario import load_scenario
    from harness.vehicle_data import load_ghame3

    scenario = load_scenario(args.scenario, require_reference=False)
    target = check_reference_target(scenario)
    settings = settings_from_config(scenario.reference.generator)
    from tqdm import tqdm

    bar = tqdm(
        total=settings.max_optimiser_iterations,
        desc=f"optimising {scenario.name} reference",
        unit="it",
        disable=args.quiet,
        leave=False,
    )
    try:
        ref = generate_reference(load_ghame3(), settings, callback=lambda _n: bar.update())
    except RuntimeError as exc:
        raise HarnessError(f"{args.scenario}: [reference.generator]: {exc}") from None
    finally:
        bar.close()
    write_reference(target, ref, settings)
    mach, q = ref.mach_q()
    i = int(np.searchsorted(ref.t_s, ref.t_final_s))
    x0, xf = ref.x[0], ref.x[i]
    max_rate_dps = np.degrees(np.abs(np.diff(ref.u[: i + 1, 0])).max() / settings.dt_s)
    print(
        f"wrote {scenario.reference.file}: {ref.t_final_s:g} s, "
        f"h {x0[0] / 1000:.2f} -> {xf[0] / 1000:.2f} km, Mach {mach[0]:.2f} -> {mach[i]:.2f}, "
        f"gamma_f {math.degrees(xf[2]):.3f} deg, q_max {q[: i + 1].max() / 1000:.1f} kPa, "
        f"|alpha rate| <= {max_rate_dps:.2f} deg/s"
    )
    return 0


# --------------------------------------------------------------------------------------------
# bench
# --------------------------------------------------------------------------------------------


def add_bench_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness bench SCENARIO [--repeat N]``."""
    parser = subparsers.add_parser(
        "bench",
        help="time each law on a scenario",
        description="Fly each method REPEAT times in this process and print the median and p95 "
        "guidance step and the whole-run wall time, as ratios against tmpsp_classic.",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument("--repeat", type=int, default=3, help="runs per method (default 3)")
    parser.add_argument("--methods", metavar="A,B", help="comma-separated subset of methods")
    parser.set_defaults(func=cmd_bench)
    return parser


def cmd_bench(args: argparse.Namespace) -> int:
    """Benchmark the laws; print absolute figures and ratios to tmpsp_classic."""
    import numpy as np

    from harness.runner import run_method
    from harness.study import prepare

    if args.repeat < 1:
        raise HarnessError(f"--repeat: expected an integer >= 1, got {args.repeat}")
    scenario, model, ref = prepare(args.scenario)
    methods = _methods_arg(args.methods) or scenario.methods
    if "tmpsp_classic" not in methods:
        methods = ("tmpsp_classic", *methods)
    if "nmpc" in methods and "proposed" not in methods:  # nmpc is read against proposed
        methods = (*methods, "proposed")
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
        "failed (recorded with its reason; the others still run).",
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

    from tqdm import tqdm

    from harness.campaign import discard_empty, format_campaign, run_campaign
    from harness.dispersions import MAX_CASES
    from harness.executors import ExecutorError
    from harness.preflight import preflight
    from harness.scenario import load_scenario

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
            executor=args.executor,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=args.resume,
            overwrite=args.overwrite,
            save_histories=args.save_histories,
            progress=progress,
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
    from harness.case import write_case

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

    from harness.check import check_results, format_check, gate_messages, verdict_json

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
        args.bounds,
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


# --------------------------------------------------------------------------------------------
# report, compare (and --report on run and campaign)
# --------------------------------------------------------------------------------------------


def _add_format_out(parser: argparse.ArgumentParser, default_out: str) -> None:
    parser.add_argument(
        "--format", metavar="F,G", help="comma-separated: html, pdf (default: both)"
    )
    parser.add_argument(
        "--out",
        metavar="PATH",
        help=f"output path; .html/.pdf is added per format (default: {default_out})",
    )


def _add_report_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--report",
        action="store_true",
        help="build DIR/report.html and DIR/report.pdf at the end (see `harness report`)",
    )


def _print_written(written: dict) -> None:
    for path in written.values():
        print(f"report: {path}")


def _report_if_asked(args: argparse.Namespace, out) -> None:
    if getattr(args, "report", False):
        from reports.build import write_report

        _print_written(write_report([out]))


def add_report_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness report RESULTS_DIR [--format html,pdf] [--out PATH]``."""
    parser = subparsers.add_parser(
        "report",
        help="self-contained HTML and PDF report of a run or campaign",
        description="Build the report of a run or campaign directory: scenario, bounds and "
        "provenance, the Table 2 analogue (runs) or the per-method campaign summary, and the "
        "figures. The HTML is one self-contained file; the PDF has the same content, paginated.",
    )
    parser.add_argument("results", metavar="RESULTS_DIR", help="a run or campaign directory")
    _add_format_out(parser, "RESULTS_DIR/report")
    parser.set_defaults(func=cmd_report)
    return parser


def cmd_report(args: argparse.Namespace) -> int:
    """Write the report files; print their paths."""
    from reports.build import parse_formats, write_report

    formats = parse_formats(_format_arg(args.format))
    out = _report_out(args.out)
    _print_written(write_report([args.results], out, formats))
    return 0


def _format_arg(value: str | None) -> str | None:
    if value is not None and not all(v.strip() for v in value.split(",")):
        raise HarnessError(f"--format: expected html, pdf or html,pdf, got {value!r}")
    return value


def _report_out(value: str | None) -> str | None:
    """Check a report's ``--out`` (a file prefix or a directory)."""
    if value is None:
        return None
    resolved = _resolve_out(value)
    if resolved.is_file() and resolved.suffix.lower() not in (".html", ".pdf"):
        raise HarnessError(f"--out {value}: is an existing file that is not a report")
    return value


def add_compare_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness compare DIR [DIR ...] [--labels a,b] [--format F] [--out PATH]``."""
    parser = subparsers.add_parser(
        "compare",
        help="one report putting several runs (or several campaigns) side by side",
        description="Compare results of one kind: point-mass against JSBSim, two guidance "
        "settings, before and after a change. Tables get one row per result, figures one line "
        "style per result; settings that differ between the results are marked.",
    )
    parser.add_argument("results", nargs="+", metavar="DIR", help="run or campaign directories")
    parser.add_argument("--labels", metavar="A,B", help="one label per DIR (default: dir names)")
    parser.add_argument(
        "--methods", metavar="A,B", help="compare only these methods (default: every method)"
    )
    _add_format_out(parser, "./comparison")
    parser.set_defaults(func=cmd_compare)
    return parser


def cmd_compare(args: argparse.Namespace) -> int:
    """Write the comparison report files; print their paths."""
    from reports.build import parse_formats, parse_labels, write_report

    labels = parse_labels(args.labels, len(args.results))
    formats = parse_formats(_format_arg(args.format))
    methods = _methods_arg(args.methods)
    _print_written(write_report(args.results, _report_out(args.out), formats, labels, methods))
    return 0


# --------------------------------------------------------------------------------------------
# margin, falsify, sensitivity: the verification studies (harness/margin.py, falsify.py,
# sensitivity.py on harness/evaluations.py)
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
    from pathlib import Path

    from tqdm import tqdm

    from harness.scenario import load_scenario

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

    from harness.margin import format_margin, run_margin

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

    from harness.falsify import format_falsify, run_falsify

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
    out, doc = _run_study(args, "falsify", run)
    print(format_falsify(doc))
    print(f"\nresults: {out}/falsify.json, {out}/worst.toml")
    _report_if_asked(args, out)
    return 0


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

    from harness.sensitivity import format_sensitivity, run_sensitivity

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


# --------------------------------------------------------------------------------------------
# Registry and entry point
# --------------------------------------------------------------------------------------------

#: The subcommands, in ``--help`` order. Each entry adds its parser and sets ``func``.
SUBCOMMANDS: tuple[Callable[[argparse._SubParsersAction], argparse.ArgumentParser], ...] = (
    add_validate_parser,
    add_run_parser,
    add_reference_parser,
    add_bench_parser,
    add_campaign_parser,
    add_case_parser,
    add_check_parser,
    add_report_parser,
    add_compare_parser,
    add_margin_parser,
    add_falsify_parser,
    add_sensitivity_parser,
)


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="harness",
        description="Verification harness for the adaptive EKF + improved T-MPSP ascent "
        "guidance of Ou et al. 2023 on the GHAME vehicle.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {harness_version()}")
    parser.add_argument(
        "-v",
        "--verbose",
        action="count",
        default=0,
        help="log more (-v: info, -vv: debug)",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add_parser in SUBCOMMANDS:
        sub = add_parser(subparsers)
        # -v after the subcommand too (`harness run x.toml -vv`); SUPPRESS keeps a -v given
        # before it.
        sub.add_argument(
            "-v", "--verbose", action="count", default=argparse.SUPPRESS, help=argparse.SUPPRESS
        )
    return parser


def _configure_logging(verbosity: int) -> None:
    level = logging.WARNING if verbosity <= 0 else logging.INFO if verbosity == 1 else logging.DEBUG
    # force: an import that configured the root logger first must not swallow -v / -vv.
    logging.basicConfig(
        level=level,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        datefmt="%H:%M:%S",
        stream=sys.stderr,
        force=True,
    )
    if verbosity >= 2:  # -vv is about the harness; third-party debug chatter stays out
        for name in ("numba", "matplotlib", "fontTools", "distributed", "asyncio", "PIL"):
            logging.getLogger(name).setLevel(logging.INFO)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the harness CLI.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; defaults to ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit code: 0 success, 2 user error (one line on stderr), 130 interrupted.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error (argparse printed it)
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    _configure_logging(args.verbose)
    _LOG.debug("harness %s: %s", harness_version(), " ".join(map(str, argv or sys.argv[1:])))
    try:
        return int(args.func(args))
    except HarnessError as exc:
        _error(str(exc))
        return EXIT_USAGE
    except KeyboardInterrupt:
        _error("interrupted")
        return EXIT_INTERRUPTED
