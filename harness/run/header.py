"""The run-independent header of ``summary.json``: the scenario, its defaults and provenance."""

from __future__ import annotations

import datetime as _dt
import functools
import json
import sys

from harness.config.scenario import Scenario, bounds_dict, scenario_from_dict
from harness.results.provenance import environment

__all__ = ["scenario_defaults", "summary_header"]


@functools.cache
def _defaults_json() -> str:
    return json.dumps(
        scenario_from_dict({}, "defaults.toml", require_reference=False).to_dict(), default=str
    )


def scenario_defaults() -> dict:
    """Every scenario key at its default, in file units (as ``Scenario.to_dict`` writes)."""
    return json.loads(_defaults_json())


def summary_header(scenario: Scenario) -> dict:
    """The run-independent part of ``summary.json``."""
    env = environment()
    return {
        "kind": "run",
        "scenario": {
            "name": scenario.name,
            "description": scenario.description,
            "path": str(scenario.path),
            "settings": scenario.to_dict(),
            # what the reports compare the settings with (they do not import the schema)
            "defaults": scenario_defaults(),
        },
        "plant": scenario.plant.type,
        "seed": scenario.seed,
        "bounds": bounds_dict(scenario.bounds),
        "harness_version": env["harness_version"],
        "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "command": " ".join(sys.argv),
        # created_utc is the time; provenance holds only what makes results reproducible.
        "provenance": {k: v for k, v in env.items() if k != "built_utc"},
        "runs": [],
    }
