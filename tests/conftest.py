"""Shared test configuration: fixtures registered by topic, ``import harness`` from a checkout.

The tiers are folders: ``unit/`` (one module, fast), ``integration/`` (JSBSim, executors, the
CLI end to end, reports) and ``acceptance/`` (Table 1 on the shipped scenarios). Fixtures live
in ``fixtures/`` by topic and are registered here, so every tier can use them:

- ``fixtures/scenarios.py``: ``repo_root``, ``tmp_scenario``;
- ``fixtures/vehicle.py``: ``ghame`` (the GHAME3 guidance model);
- ``fixtures/acceptance.py``: ``meets_table1`` (the shared Table 1 check);
- ``fixtures/results.py``: ``run_dir``, ``run_dir_b``, ``hostile_dir``, ``campaign_dir``
  (real small results, made once per session, for the report tests) and ``run_report``.

Markers (registered in ``pyproject.toml``): ``jsbsim`` on every test that runs JSBSim,
``slow`` on long studies, left out of the default run (``pytest -m slow`` runs them).
"""

from __future__ import annotations

import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
if str(REPO_ROOT) not in sys.path:
    sys.path.insert(0, str(REPO_ROOT))

pytest_plugins = [
    "tests.fixtures.scenarios",
    "tests.fixtures.vehicle",
    "tests.fixtures.acceptance",
    "tests.fixtures.results",
]
