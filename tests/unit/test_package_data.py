"""A wheel carries every file the JSBSim plant reads: each aircraft, system, script and planet
file of ``aircraft/`` and each deck of ``aircraft/decks`` matches a package-data pattern of
pyproject.toml, and the scenario's default aircraft is found through importlib.resources.
(``.ci/run`` also installs the wheel into a fresh virtualenv and flies ``jsbsim_nominal``.)
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def _shipped(package: str) -> tuple[Path, set[Path]]:
    config = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    patterns = config["tool"]["setuptools"]["package-data"][package]
    root = REPO / package.replace(".", "/")
    return root, {p for pattern in patterns for p in root.glob(pattern)}


def test_every_aircraft_file_is_package_data():
    root, shipped = _shipped("aircraft")
    needed = set(root.rglob("*.xml"))
    missing = sorted(str(p.relative_to(root)) for p in needed - shipped)
    assert len(needed) >= 5, f"expected the aircraft, system, script, init, planet; got {needed}"
    assert not missing, (
        f"expected every aircraft file in [tool.setuptools.package-data], missing {missing}"
    )


def test_every_deck_is_package_data():
    root, shipped = _shipped("aircraft")
    needed = set((root / "decks").glob("*.asc"))
    assert needed and needed <= shipped, f"decks not shipped: {sorted(needed - shipped)}"


def test_default_aircraft_is_found_with_importlib_resources():
    from harness.config.scenario import scenario_from_dict

    s = scenario_from_dict(
        {"reference": {"file": "paper_reference.csv"}, "plant": {"type": "jsbsim"}},
        REPO / "scenarios" / "x.toml",
    )
    want = resources.files("aircraft").joinpath("ghame", "ghame.xml")
    assert Path(s.plant.aircraft) == Path(str(want)), f"expected {want}, got {s.plant.aircraft}"
    assert Path(s.plant.aircraft).is_file(), f"expected the aircraft file at {s.plant.aircraft}"
