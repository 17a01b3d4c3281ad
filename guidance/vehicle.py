"""GHAME point-mass vehicle model (GHAME3 polar and propulsion deck).

The paper (Ou et al. 2023) gives the point-mass equations but no vehicle numbers; its thrust law
and control bounds are those of GHAME (see ``harness/data/ghame/PROVENANCE.md``). Constants are
from the vehicle README; the aerodynamic and propulsion tables come from the GHAME3 decks, with
alpha in degrees inside the tables.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass, field

from guidance.errors import TableRangeError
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

THROTTLE_IDLE = 0.05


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
    _fast: tuple | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # All seven GHAME3 tables share one set of Mach breakpoints: locate Mach once per
        # evaluation instead of seven times (the lookups dominate the closed loop's cost).
        mach_tables = (self.cd0, self.cl0, self.ckk, self.cla, self.cla0)
        bp = self.cd0.x
        if all(t.x == bp for t in mach_tables) and self.ca.x2 == bp and self.spi.x2 == bp:
            fast = (bp, tuple(t.y for t in mach_tables))
            object.__setattr__(self, "_fast", fast)

    def coefficients(self, mach: float, alpha_deg: float, throttle: float) -> tuple[float, ...]:
        """All table values and slopes at one flight condition.

        Returns
        -------
        tuple of float
            ``(cd0, cd0_M, cl0, cl0_M, ckk, ckk_M, cla, cla_M, cla0, cla0_M,
            ct, dct/dalpha_deg, dct/dM, isp, disp/dthrottle, disp/dM)``.
        """
        if self._fast is None:
            return (
                *self.cd0.value_slope(mach),
                *self.cl0.value_slope(mach),
                *self.ckk.value_slope(mach),
                *self.cla.value_slope(mach),
                *self.cla0.value_slope(mach),
                *self.ca.value_gradient(alpha_deg, mach),
                *self.spi.value_gradient(throttle, mach),
            )
        bp, (y_cd0, y_cl0, y_ckk, y_cla, y_cla0) = self._fast
        j, t = _segment(bp, mach, "GHAME3 (Mach tables)", "Mach")
        j1 = j + 1
        dm = bp[j1] - bp[j]
        ca, spi = self.ca, self.spi
        i, s = _segment(ca.x1, alpha_deg, ca.name, "alpha_deg")
        z0, z1 = ca.z[i], ca.z[i + 1]
        a00, a01, a10, a11 = z0[j], z0[j1], z1[j], z1[j1]
        aa, ab = a00 + t * (a01 - a00), a10 + t * (a11 - a10)
        k, r = _segment(spi.x1, throttle, spi.name, "throttle")
        w0, w1 = spi.z[k], spi.z[k + 1]
        b00, b01, b10, b11 = w0[j], w0[j1], w1[j], w1[j1]
        ba, bb = b00 + t * (b01 - b00), b10 + t * (b11 - b10)
        d_cd0, d_cl0, d_ckk = y_cd0[j1] - y_cd0[j], y_cl0[j1] - y_cl0[j], y_ckk[j1] - y_ckk[j]
        d_cla, d_cla0 = y_cla[j1] - y_cla[j], y_cla0[j1] - y_cla0[j]
        return (
            y_cd0[j] + t * d_cd0,
            d_cd0 / dm,
            y_cl0[j] + t * d_cl0,
            d_cl0 / dm,
            y_ckk[j] + t * d_ckk,
            d_ckk / dm,
            y_cla[j] + t * d_cla,
            d_cla / dm,
            y_cla0[j] + t * d_cla0,
            d_cla0 / dm,
            aa + s * (ab - aa),
            (ab - aa) / (ca.x1[i + 1] - ca.x1[i]),
            ((1.0 - s) * (a01 - a00) + s * (a11 - a10)) / dm,
            ba + r * (bb - ba),
            (bb - ba) / (spi.x1[k + 1] - spi.x1[k]),
            ((1.0 - r) * (b01 - b00) + r * (b11 - b10)) / dm,
        )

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


def _segment(bp: tuple[float, ...], x: float, table: str, variable: str) -> tuple[int, float]:
    """Segment index and fraction of ``x`` in ``bp``, as guidance.tables does it."""
    lo, hi = bp[0], bp[-1]
    slack = 1e-9 * max(1.0, abs(lo), abs(hi))
    if not (lo - slack <= x <= hi + slack):  # also rejects NaN
        raise TableRangeError(
            f"table {table}: {variable} = {x:.6g} outside the data range [{lo:g}, {hi:g}]"
        )
    i = min(max(bisect_right(bp, x) - 1, 0), len(bp) - 2)
    return i, (x - bp[i]) / (bp[i + 1] - bp[i])
