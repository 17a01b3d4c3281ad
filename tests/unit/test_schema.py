"""The schema engine (harness.config.schema): tables that inherit an algorithm's settings dataclass.

The scenario's messages are tested in test_scenario.py; here, the inheritance that makes
``TmpspSettings`` and ``ControlBounds`` the one definition of the guidance settings and control
bounds: defaults taken from the base, converted to file units, keys placed where declared, and
a table that forgets or invents a field is refused when it is declared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

from guidance.tmpsp import ControlBounds, TmpspSettings
from harness.config.scenario import load_scenario
from harness.config.schema import (
    DEG,
    Context,
    Integer,
    Key,
    Number,
    inherited_keys,
    key,
    parse_table,
    schema_of,
    schema_table,
    to_file,
)
from harness.errors import ScenarioError


@dataclass(frozen=True)
class _Base:
    """An algorithm's settings: SI, radians."""

    tilt_rad: float = math.radians(3.0)
    count: int = 4


@schema_table
@dataclass(frozen=True, kw_only=True)
class _Table(_Base):
    """A file table adding one key before and one after the inherited ones."""

    first_s: float = key(1.5, Number(gt=0.0))
    _inherited_keys: ClassVar[dict[str, Key]] = inherited_keys(
        _Base, tilt_rad=Key(Number(le=10.0), unit=DEG), count=Key(Integer(ge=1))
    )
    last_m: float = key(2.0, Number())


CTX = Context(path="t.toml", directory=Path("."), require_reference=False)


def test_inherited_defaults_come_from_the_base_in_file_units():
    _, values = parse_table(_Table, {}, "t", CTX)
    assert values == {"first_s": 1.5, "tilt_deg": 3.0, "count": 4, "last_m": 2.0}, (
        f"expected the base's 3 deg and 4 as file defaults, got {values}"
    )


def test_inherited_keys_are_placed_where_declared_and_converted():
    assert list(schema_of(_Table)) == ["first_s", "tilt_deg", "count", "last_m"]
    obj, _ = parse_table(_Table, {"tilt_deg": 6.0, "count": 2}, "t", CTX)
    assert isinstance(obj, _Base), "the table is the algorithm's settings object"
    np.testing.assert_allclose(obj.tilt_rad, math.pi / 30.0, rtol=1e-15, err_msg="6 deg in rad")
    assert to_file(obj, CTX) == {"first_s": 1.5, "tilt_deg": 6.0, "count": 2, "last_m": 2.0}


def test_inherited_keys_are_checked_like_own_keys():
    with pytest.raises(ScenarioError, match=r"^t.toml: \[t\] tilt_deg: expected a number <= 10"):
        parse_table(_Table, {"tilt_deg": 12.0}, "t", CTX)


@pytest.mark.parametrize(
    ("keys", "match"),
    [
        ({"tilt_rad": Key(Number())}, r"missing \['count'\]"),
        (
            {"tilt_rad": Key(Number()), "count": Key(Integer()), "spin": Key(Number())},
            r"unknown \['spin'\]",
        ),
        ({"tilt_rad": Key(Number(), 3.0), "count": Key(Integer())}, "default comes from _Base"),
    ],
)
def test_a_table_must_give_every_inherited_field_and_no_default(keys, match):
    with pytest.raises(TypeError, match=match):
        inherited_keys(_Base, **keys)


def test_scenario_guidance_and_bounds_are_the_algorithm_objects(tmp_scenario):
    s = load_scenario(
        tmp_scenario(
            """
            [guidance]
            horizon = 9
            window_step_s = 1.5
            [bounds]
            alpha_max_deg = 10.0
            throttle_max = 1.5
            alpha_rate_max_dps = 2.0
            """
        )
    )
    assert isinstance(s.guidance, TmpspSettings), "[guidance] must be a TmpspSettings"
    assert (s.guidance.horizon, s.guidance.window_step_s) == (9, 1.5)
    assert isinstance(s.bounds, ControlBounds), "[bounds] must be a ControlBounds"
    # ControlBounds.limit with the file's numbers: box (5) at 10 deg and 1.5, rate (6) 2 deg/s.
    u = s.bounds.limit(np.array([math.radians(15.0), 3.0]), np.array([math.radians(9.5), 1.0]), 1.0)
    np.testing.assert_allclose(u, [math.radians(10.0), 1.5], rtol=1e-15, err_msg="box limits")
    u = s.bounds.limit(np.array([math.radians(5.0), 1.0]), np.array([math.radians(9.5), 1.0]), 1.0)
    np.testing.assert_allclose(u[0], math.radians(7.5), rtol=1e-15, err_msg="9.5 - 2 deg/s * 1 s")
