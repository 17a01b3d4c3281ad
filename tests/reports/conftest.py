"""Real small results for the report tests, made once per session.

- ``run_dir``: ``paper_comparison`` with open_loop, proposed and mpsp with Padhi's full step
  (no trust region: it fails by leaving the atmosphere model, a real failed method);
- ``run_dir_b``: the same with 5 % denser air instead of 10 % (the "other result" of a compare);
- ``campaign_dir``: a 3-case LHS campaign of open_loop and proposed over drho, run serially;
- ``hostile_dir``: open_loop on a scenario whose name and description are HTML and mathtext.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from harness.scenario import scenario_from_dict
from harness.study import prepare, run_and_store

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "paper_comparison.toml"
HOSTILE_NAME = "<script>alert(1)</script>"
HOSTILE_DESCRIPTION = 'costs $5 & "quotes" <b>bold</b> $\\alpha$'


def _run(out: Path, methods: tuple[str, ...], **changes: dict) -> Path:
    scenario, model, ref = prepare(SCENARIO)
    if changes:
        data = copy.deepcopy(scenario.to_dict())
        for table, values in changes.items():
            if isinstance(values, dict):
                data[table].update(values)
            else:
                data[table] = values
        scenario = scenario_from_dict(data, SCENARIO)
    run_and_store(scenario, model, ref, out, methods)
    return out


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run directory of paper_comparison: open_loop, proposed, mpsp (mpsp fails)."""
    return _run(
        tmp_path_factory.mktemp("run") / "nominal",
        ("open_loop", "proposed", "mpsp"),
        guidance={"mpsp_trust_fraction": 0.0},
    )


@pytest.fixture(scope="session")
def run_dir_b(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The same scenario with drho = 0.05: open_loop and proposed."""
    return _run(
        tmp_path_factory.mktemp("run") / "lighter",
        ("open_loop", "proposed"),
        deviations={"drho": 0.05},
    )


@pytest.fixture(scope="session")
def hostile_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """open_loop on a scenario named with HTML and described with HTML and mathtext."""
    return _run(
        tmp_path_factory.mktemp("run") / "hostile",
        ("open_loop",),
        name=HOSTILE_NAME,
        description=HOSTILE_DESCRIPTION,
    )


@pytest.fixture(scope="session")
def campaign_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real 3-case campaign (serial executor) of open_loop and proposed over drho."""
    from harness.campaign import run_campaign

    scenario, _, _ = prepare(SCENARIO)
    data = copy.deepcopy(scenario.to_dict())
    data["campaign"] = {
        "samples": 3,
        "seed": 7,
        "sampler": "lhs",
        "methods": ["open_loop", "proposed"],
        "dispersions": {"deviations.drho": {"dist": "uniform", "low": -0.1, "high": 0.1}},
    }
    out = tmp_path_factory.mktemp("campaign") / "mc"
    run_campaign(scenario_from_dict(data, SCENARIO), out, executor="serial")
    return out
