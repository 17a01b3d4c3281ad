"""``harness validate SCENARIO [SCENARIO ...]``: every check any command would run on a file.

A scenario ``validate`` accepts is one that ``run``, ``campaign`` and the studies accept:
the schema (:func:`harness.config.scenario.load_scenario`), the reference file and its
sidecar, the aircraft file and the JSBSim plant built from it at the initial state, the
campaign's case table (its size and every drawn value in its key's range), and the
``[margin]`` axes as ``harness margin`` checks them (:func:`harness.run.preflight.preflight`,
:func:`harness.studies.margin.margin_axes`).
"""

from __future__ import annotations

import argparse
import logging

from harness.cli.options import EXIT_USAGE, print_error
from harness.errors import HarnessError

__all__ = ["add_parser", "check_scenario", "run"]

_LOG = logging.getLogger("harness.cli.app")


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness validate SCENARIO [SCENARIO ...]``."""
    parser = subparsers.add_parser(
        "validate",
        help="check scenario files",
        description="Load and validate scenario files with every check a command would run on "
        "them; print 'ok: <path>' for each good one and one error line for each bad one (exit "
        "code 2 if any is bad).",
    )
    parser.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument(
        "--allow-missing-reference",
        action="store_true",
        help="do not require the [reference] file to exist (it is generated later)",
    )
    parser.set_defaults(func=run)
    return parser


def check_scenario(path: str, *, require_reference: bool = True):
    """Load `path` and run on it every check a command would run; the scenario.

    Raises
    ------
    HarnessError
        The first check that fails, as that command would report it.
    """
    from harness.config.scenario import load_scenario
    from harness.run.preflight import preflight
    from harness.studies.margin import margin_axes

    scenario = load_scenario(path, require_reference=require_reference)
    preflight(scenario, reference=require_reference, cases=True, plant=True)
    if scenario.margin:
        margin_axes(scenario)
    return scenario


def run(args: argparse.Namespace) -> int:
    """Validate each scenario file; return 0 if all are valid, else 2."""
    status = 0
    for path in args.scenarios:
        try:
            scenario = check_scenario(path, require_reference=not args.allow_missing_reference)
        except HarnessError as exc:
            print_error(str(exc))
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
