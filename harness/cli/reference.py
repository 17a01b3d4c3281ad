"""``harness reference SCENARIO``: regenerate a scenario's reference trajectory.

The reference is written beside its scenario (the scenario's ``[reference] file``), through
the one command path: the place is checked as any ``--out`` is, and its folder is locked while
it is written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from harness.cli.options import QUIET, SCENARIO
from harness.cli.output import locked, output_file
from harness.errors import HarnessError

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``harness reference SCENARIO``."""
    parser = subparsers.add_parser(
        "reference",
        parents=[SCENARIO, QUIET],
        help="regenerate a scenario's reference trajectory",
        description="Optimise the reference ascent from the scenario's [reference.generator] "
        "settings and write it to the scenario's [reference] file (CSV + JSON sidecar).",
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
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
    output_file(scenario.reference.file, "[reference] file")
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
    try:
        findings = check_reference(ref, settings)
        with locked(Path(scenario.reference.file).parent):
            write_reference(target, ref, settings, warnings=findings)
    except OSError as exc:
        raise HarnessError(
            f"{scenario.reference.file}: cannot write the reference: {exc.strerror or exc}"
        ) from None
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
