"""Checks of the files a scenario names, shared by ``validate``, ``run`` and ``campaign``.

The scenario loader checks keys and that named files exist; this module reads them the way a
run will (the reference CSV and its sidecar, the JSBSim aircraft XML) and, for a campaign,
draws the case table, so that ``harness validate`` refuses exactly what ``run`` and
``campaign`` would refuse, with the same one-line message.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from guidance.reference import Reference
from harness.config.scenario import GUST_VELOCITY_KEYS, Scenario
from harness.errors import ScenarioError

__all__ = ["check_aircraft", "check_plant", "preflight"]


def check_aircraft(scenario: Scenario) -> None:
    """Check that ``[plant] aircraft`` is a JSBSim aircraft file (XML, root ``fdm_config``).

    Raises
    ------
    ScenarioError
        A file that is not text, not XML, or not a JSBSim aircraft.
    """
    path = Path(scenario.plant.aircraft)

    def bad(why: str) -> ScenarioError:
        return ScenarioError(scenario.path, "plant.aircraft", f"{path}: {why}")

    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise bad(f"cannot read: {exc.strerror or exc}") from None
    if b"\0" in raw[:8192]:
        raise bad("a binary file, not a JSBSim aircraft XML")
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:
        raise bad(f"not valid XML ({exc})") from None
    if root.tag != "fdm_config":
        raise bad(f"not a JSBSim aircraft (root element <{root.tag}>, expected <fdm_config>)")


def check_plant(scenario: Scenario, ref: Reference) -> None:
    """Build the scenario's truth plant at its initial state, as a run does, and drop it.

    What a run refuses of the plant (JSBSim cannot load the aircraft, a property the plant
    needs is missing from it, the initial mass or state lies outside the aircraft's) is refused
    here, before anything flies. A plant that loads but cannot be trimmed is a failed run, not
    a bad input, and passes.

    Raises
    ------
    PlantError
        As the plant raises it (a :class:`~harness.errors.HarnessError`).
    """
    from harness.config.vehicle_data import load_ghame3
    from harness.errors import PlantFailure
    from harness.sim.closed_loop import initial_truth_state
    from harness.sim.plants import make_plant

    period = scenario.guidance.period_s
    try:
        make_plant(
            scenario,
            load_ghame3(),
            ref,
            initial_truth_state(scenario, ref),
            ref.control_at(0.5 * period),
            scenario.bounds,
        )
    except PlantFailure:
        pass


def _check_gust_starts_in_flight(scenario: Scenario, t_final_s: float) -> None:
    """A ``[mismatch]`` gust must start before the reference flight ends."""
    mis = scenario.mismatch
    if not any(getattr(mis, k) for k in GUST_VELOCITY_KEYS):
        return
    if mis.gust_start_s >= t_final_s:
        raise ScenarioError(
            scenario.path,
            "mismatch.gust_start_s",
            f"the gust must start inside the reference flight ({t_final_s:g} s), "
            f"got {mis.gust_start_s:g}",
        )


def preflight(
    scenario: Scenario, *, reference: bool = True, cases: bool = False, plant: bool = False
) -> Reference | None:
    """Read and check everything a run (or a campaign) of `scenario` will read.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.
    reference : bool
        Read and check the ``[reference]`` file and its sidecar (False: the reference is
        generated later).
    cases : bool
        Also draw the campaign's case table (size limits, drawn values in each key's range)
        when the scenario has dispersions.
    plant : bool
        Also build the truth plant as a run does (:func:`check_plant`; needs `reference`).

    Returns
    -------
    Reference or None
        The reference trajectory, when read.

    Raises
    ------
    ScenarioError
        On a bad reference file or sidecar, a guidance period not shorter than the reference
        flight, a ``[mismatch]`` gust starting after it, a bad aircraft file, a case table too
        large, or a drawn value out of range.
    PlantError
        With `plant`: a plant the run could not build.
    """
    from harness.config.reference_io import read_reference

    ref = None
    if reference:
        ref = read_reference(scenario.reference.file)
        if scenario.guidance.period_s >= ref.t_final_s:
            raise ScenarioError(
                scenario.path,
                "guidance.period_s",
                f"must be shorter than the reference flight ({ref.t_final_s:g} s), "
                f"got {scenario.guidance.period_s:g}",
            )
        _check_gust_starts_in_flight(scenario, ref.t_final_s)
    if scenario.plant.type == "jsbsim":
        check_aircraft(scenario)
        if plant and ref is not None:
            check_plant(scenario, ref)
    if cases and scenario.campaign.dispersions:
        from harness.run.campaign import build_cases

        build_cases(scenario)
    return ref
