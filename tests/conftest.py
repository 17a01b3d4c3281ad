"""Shared fixtures; also makes ``import harness`` work from a checkout without installing."""

from __future__ import annotations

import shutil
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
if str(REPO_ROOT) not in sys.path:
    sys.path.insert(0, str(REPO_ROOT))


@pytest.fixture
def repo_root() -> Path:
    """The repository root (where ``harness/`` lives)."""
    return REPO_ROOT


@pytest.fixture
def tmp_scenario(tmp_path: Path) -> Callable[..., Path]:
    """Factory writing a scenario TOML into ``tmp_path`` and returning its path.

    ``tmp_scenario(text, name="scenario.toml", reference="paper_reference.csv")``: `text` is
    dedented; unless `reference` is None, a reference CSV of that name is created next
    to the file (a copy of the shipped reference and its sidecar) so that
    ``load_scenario(..., require_reference=True)`` and ``harness validate`` pass.
    """

    def make(
        text: str = "",
        name: str = "scenario.toml",
        reference: str | None = "paper_reference.csv",
    ) -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")
        if reference is not None:
            # The shipped reference and its sidecar: `validate` reads both, as `run` does.
            target = path.parent / reference
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(REPO_ROOT / "scenarios" / "paper_reference.csv", target)
            shutil.copyfile(
                REPO_ROOT / "scenarios" / "paper_reference.json", target.with_suffix(".json")
            )
        return path

    return make
