"""GHAME point-mass vehicle model (GHAME3 polar and propulsion deck).

The paper (Ou et al. 2023) gives the point-mass equations but no vehicle numbers; its thrust law
and control bounds are those of GHAME (see ``aircraft/decks/PROVENANCE.md``). Constants are
from the vehicle README; the aerodynamic and propulsion tables come from the GHAME3 decks, with
alpha in degrees inside the tables.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from guidance.core import tables as _core
from guidance.core.errors import raise_status
from guidance.ghame_constants import (  # noqa: F401  (re-exported)
    CAPTURE_AREA_M2,
    CHORD_M,
    FUEL_AIR_RATIO,
    FUEL_MASS_KG,
    GROSS_MASS_KG,
    S_REF_M2,
    SPAN_M,
)
from guidance.tables import Table1D, Table2D, parse_deck


@dataclass(frozen=True)
class GhameModel:
    """Tables and constants of the GHAME3 point-mass model.

    Parameters
    ----------
    cd0, cl0, ckk, cla, cla0 : Table1D
        Drag polar in Mach: C_L = cla0 + cla * alpha_deg, C_D = cd0 + ckk (C_L - cl0)^2.
    ca : Table2D
        Capture-area ratio ca(alpha_deg, Mach), the thrust coefficient C_T of eq. (2).
    spi : Table2D
        Specific impulse spi(throttle, Mach) [s].
    s_ref_m2, capture_area_m2 : float
        Reference and capture areas.
    """

    cd0: Table1D
    cl0: Table1D
    ckk: Table1D
    cla: Table1D
    cla0: Table1D
    ca: Table2D
    spi: Table2D
    s_ref_m2: float = S_REF_M2
    capture_area_m2: float = CAPTURE_AREA_M2
    arrays: np.ndarray = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # The compiled core (guidance.core.tables) holds the tables as arrays and locates Mach
        # once per evaluation for all seven: they must share one set of Mach breakpoints.
        mach_tables = (self.cd0, self.cl0, self.ckk, self.cla, self.cla0)
        bp = self.cd0.x
        if not (all(t.x == bp for t in mach_tables) and self.ca.x2 == bp and self.spi.x2 == bp):
            raise ValueError("GHAME3 tables must share one set of Mach breakpoints")
        arrays = _core.pack(
            bp,
            [t.y for t in mach_tables],
            self.ca.x1,
            self.ca.z,
            self.spi.x1,
            self.spi.z,
            (self.s_ref_m2, self.capture_area_m2),
        )
        object.__setattr__(self, "arrays", arrays)

    def coefficients(self, mach: float, alpha_deg: float, throttle: float) -> tuple[float, ...]:
        """All table values and slopes at one flight condition.

        Returns
        -------
        tuple of float
            ``(cd0, cd0_M, cl0, cl0_M, ckk, ckk_M, cla, cla_M, cla0, cla0_M,
            ct, dct/dalpha_deg, dct/dM, isp, disp/dthrottle, disp/dM)``.

        Raises
        ------
        TableRangeError
            If Mach, alpha or the throttle leaves its table.
        """
        status, bad, c = _core.coefficients(
            self.arrays, float(mach), float(alpha_deg), float(throttle)
        )
        raise_status(status, bad, self)
        return c

    @classmethod
    def from_decks(cls, aero_deck_text: str, prop_deck_text: str) -> GhameModel:
        """Build the model from the GHAME3 aero and propulsion deck texts."""
        aero = parse_deck(aero_deck_text)
        prop = parse_deck(prop_deck_text)

        def mach1(name: str) -> Table1D:
            t = aero[name]
            return Table1D(t.name, t.x, t.y, variable="Mach")

        def two(name: str, first: str) -> Table2D:
            t = prop[name]
            return Table2D(t.name, t.x1, t.x2, t.z, variables=(first, "Mach"))

        return cls(
            cd0=mach1("cd0_vs_mach"),
            cl0=mach1("cl0_vs_mach"),
            ckk=mach1("ckk_vs_mach"),
            cla=mach1("cla_vs_mach"),
            cla0=mach1("cla0_vs_mach"),
            ca=two("ca_vs_alpha_mach", "alpha_deg"),
            spi=two("spi_vs_throttle_mach", "throttle"),
        )
