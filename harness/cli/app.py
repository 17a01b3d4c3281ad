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

and registering it is one line: append ``add_<name>_parser`` to :data:`SUBCOMMANDS`. This module
holds validate, run, reference, bench, report and compare; :mod:`harness.cli.campaign` holds
campaign, case and check, :mod:`harness.cli.studies` margin, falsify and sensitivity, and
:mod:`harness.cli.options` the helpers they share (re-exported here).

A :class:`~harness.errors.HarnessError` raised by a subcommand is printed as one line,
``error: <message>``, on stderr with exit code 2 and no traceback; the message itself starts
with the offending file (or the offending option). Ctrl-C exits with 130. Any other exception is a
bug and propagates with its traceback.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Callable, Sequence

from harness.cli.campaign import add_campaign_parser, add_case_parser, add_check_parser
from harness.cli.campaign import cmd_campaign as cmd_campaign
from harness.cli.campaign import cmd_case as cmd_case
from harness.cli.campaign import cmd_check as cmd_check
from harness.cli.options import EXIT_INTERRUPTED, EXIT_USAGE, _error
from harness.cli.options import _add_report_flag as _add_report_flag
from harness.cli.options import _methods_arg as _methods_arg
from harness.cli.options import _one_kind as _one_kind
from harness.cli.options import _out_dir as _out_dir
from harness.cli.options import _print_written as _print_written
from harness.cli.options import _report_if_asked as _report_if_asked
from harness.cli.options import _resolve_out as _resolve_out
from harness.cli.options import safe_folder_name as safe_folder_name
from harness.cli.studies import add_falsify_parser, add_margin_parser, add_sensitivity_parser
from harness.cli.studies import cmd_falsify as cmd_falsify
from harness.cli.studies import cmd_margin as cmd_margin
from harness.cli.studies import cmd_sensitivity as cmd_sensitivity
from harness.errors import HarnessError
from harness.results.provenance import harness_version

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

_LOG = logging.getLogger(__name__)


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
    from harness.config.scenario import load_scenario
    from harness.run.preflight import preflight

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


def cmd_run(args: argparse.Namespace) -> int:
    """Run a scenario; 0 if every run finished, 1 if any failed."""
    from tqdm import tqdm

    from harness.run.single import format_table, prepare, run_and_store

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

    from guidance.reference import check_reference, generate_reference
    from harness.config.reference_io import (
        check_reference_target,
        settings_from_config,
        write_reference,
    )
    from harness.config.scenario import load_scenario
    from harness.config.vehicle_data import load_ghame3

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
    findings = check_reference(ref, settings)
    write_reference(target, ref, settings, warnings=findings)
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
    for finding in findings:  # also in the sidecar's "warnings"
        print(f"warning: reference: {finding.message}", file=sys.stderr)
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

    from harness.run.single import prepare
    from harness.sim.closed_loop import run_method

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
# report, compare (the --report flag of run, campaign and the studies: harness/cli/options.py)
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
    __import__("harness.cli.ladder", fromlist=["_"]).add_ladder_parser,
    __import__("harness.cli.reliability", fromlist=["_"]).add_reliability_parser,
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
