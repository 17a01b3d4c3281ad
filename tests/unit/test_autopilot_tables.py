"""The autopilot's table lookups (aircraft/autopilot_design.py): one segment search per point."""

from __future__ import annotations

import numpy as np

from aircraft.autopilot_design import _AT_ALPHA, NominalTables


def test_values_are_the_per_table_lookups_bit_for_bit():
    """``NominalTables.values`` (one search for all tables) returns exactly what each table's
    own lookup returns, inside the decks and beyond their ends (held end values), so the gain
    schedule is unchanged by it."""
    tables = NominalTables.load()
    rng = np.random.default_rng(7)
    points = [(-3.0, 0.4), (21.0, 24.0), (-10.0, 30.0), (4.3, 5.0)]
    points += [(rng.uniform(-6.0, 25.0), rng.uniform(0.1, 30.0)) for _ in range(500)]
    for alpha_deg, mach in points:
        got = tables.values(_AT_ALPHA, alpha_deg, mach)
        want = [tables(name, alpha_deg, mach) for name in _AT_ALPHA]
        assert got == want, f"alpha {alpha_deg} deg, Mach {mach}: {got} != {want}"
