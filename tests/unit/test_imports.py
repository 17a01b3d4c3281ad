"""Light imports: the schema and the reports load no estimator, QP solver, JSBSim or numba."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# numba and daqp: the compiled core (guidance/core) and its QP; the schema reads its settings
# from guidance.settings, so `harness validate` compiles and loads none of them.
HEAVY = ("filterpy", "qpsolvers", "jsbsim", "numba", "daqp")


def _loaded(module: str, prefixes: tuple[str, ...]) -> list[str]:
    code = (
        f"import {module}, sys; print(sorted(m for m in sys.modules if m.startswith({prefixes!r})))"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    return eval(out.stdout)  # noqa: S307 - our own subprocess prints a list of names


def test_reports_import_no_simulation():
    loaded = _loaded("reports.build", ("guidance", *HEAVY))
    assert loaded == [], f"import reports.build loaded {loaded}"


@pytest.mark.parametrize("module", ["harness.config.scenario", "harness.results.contract"])
def test_schema_and_summary_load_nothing_heavy(module):
    loaded = _loaded(module, HEAVY)
    assert loaded == [], f"import {module} loaded {loaded}"


def test_summary_imports_only_numpy_stdlib_and_light_harness_modules():
    loaded = _loaded("harness.results.contract", ("harness", "guidance", "pandas", "scipy"))
    assert set(loaded) <= {
        "harness",
        "harness.results",
        "harness.results.contract",
        "harness.errors",
        "harness.results.io",
        "harness.results.requirements",
        "harness.results.verdict",
    }, loaded


def test_schema_loads_only_the_light_guidance_modules():
    loaded = _loaded("harness.config.scenario", ("guidance",))
    light = {"guidance", "guidance.ghame_constants", "guidance.names", "guidance.settings"}
    assert set(loaded) <= light, (
        f"import harness.config.scenario loaded {sorted(set(loaded) - light)}"
    )
