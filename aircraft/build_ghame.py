"""Generate the JSBSim GHAME aircraft ``aircraft/ghame/ghame.xml`` from the GHAME6 decks.

Run ``python -m aircraft.build_ghame`` (optionally ``--out-dir DIR``) to regenerate the committed
file; ``build(out_dir)`` does the same from Python. The input decks are
``aircraft/decks/ghame6_aero_deck.asc`` and ``ghame6_prop_deck.asc`` (P. H. Zipfel's CADAC
GHAME decks, derived from White & Sofge (eds.), *Handbook of Intelligent Control*, ch. 11, 1992;
see ``aircraft/decks/PROVENANCE.md``). The decks are parsed by the small parser in this file
(format: ``shared/vehicle/README.md``, "Deck format"); the generated XML holds every table
unchanged. Stock JSBSim 1.3.x loads the result with
``FGFDMExec(root_dir=<repo>/aircraft)``, ``set_aircraft_path(".")``, ``load_model("ghame")``
(or with ``root_dir=<repo>``, whose default aircraft path is ``<repo>/aircraft``).

Mass and inertia
----------------
The README gives the inertia at full fuel and at burn-out and says it is linear in the fuel
expended. JSBSim builds the inertia from the empty-vehicle tensor, the tanks and point masses,
so the generated aircraft reproduces the README's law with three pieces, all with the tank and
the empty CG at the same point (the CG therefore never moves):

* ``<mass_balance>`` holds the burn-out (empty) tensor and mass 136077 - 81646 = 54431 kg;
* the single fuel tank (81646 kg) sits at the CG, so JSBSim's parallel-axis term for it is
  zero, and carries a ``grain_config type="FUNCTION"`` whose Ixx, Iyy, Izz are
  ``fill_fraction * (I_full - I_empty)``; JSBSim re-evaluates it whenever the contents change;
* a tank cannot carry a product of inertia, so the J13 increment comes from four point masses
  at ``(+-a, 0, +-a)`` (a = 5 m) weighing ``+w, +w, -w, -w``: zero net mass and zero first
  moment (mass and CG untouched), zero contribution to Ixx, Iyy, Izz, and ``-4 w a^2`` to J13.
  The flight control section sets ``w = -fill_fraction * dJ13 / (4 a^2)`` every frame (before
  JSBSim's mass balance runs).

How close JSBSim comes to the README's linear law (JSBSim 1.3.3, ``get_J()`` converted back
with the exact 1 slug ft^2 = 1.3558179 kg m^2; relative error, JSBSim vs README):

============  ==========  ==========  ==========
fuel          full        half        empty
============  ==========  ==========  ==========
Ixx, Iyy, Izz -9.0e-5     -9.0e-5     -9.0e-5
Ixz           -5.7e-5     -7.0e-5     -9.0e-5
mass, CG      exact       exact       exact
============  ==========  ==========  ==========

The residual is JSBSim's own KG*M2 -> SLUG*FT2 factor (1/1.35594 instead of 1/1.3558179) on the
unit-attributed XML values; the point-mass Ixz part goes through JSBSim's exact lb, ft
conversions. ``tests/integration/test_ghame_aircraft.py`` checks all three fill levels to 2e-4.

Product of inertia
------------------
The README gives "Ixz 0.38e6 / 0.24e6 kg m^2" without a sign convention. CADAC's GHAME6, whose
decks these are, puts +0.38e6 in its tensor element J13 (``IBBB0`` and ``IBBB1`` in
``example/GHAME6/propulsion.cpp``) and integrates w' = I^-1 (M - w x I w) with that tensor, so
its product integral(x z dm) is -0.38e6. The aircraft matches CADAC (its only flown reference:
``shared/reference/cadac_ghame6``; ``tests/acceptance/test_cadac_ghame6.py``): JSBSim's tensor
element ``J[0, 2]`` (the property ``inertia/ixz-slugs_ft2``) is +J13. With
``negated_crossproduct_inertia="false"`` the XML's ``<ixz>`` is +integral(x z dm) and enters
the tensor as -ixz (FGMassBalance), so the XML carries ixz = -J13 and the quadrupole weights
w = -fill dJ13 / (4 a^2).

Other modelling choices (details in the XML comments)
-----------------------------------------------------
* Forces use JSBSim's STABILITY frame (X = drag, positive aft; Y = side force; Z = lift,
  positive up), which is the README's stability-axis definition also at non-zero sideslip;
  JSBSim's DRAG/SIDE/LIFT axes would be wind axes. Moments are body axes about the CG.
* Thrust: an external force along body x through the CG; the thrust law and the fuel flow
  T / (g0 Isp) (0 when Isp = 0) are propulsion-section functions of the current frame; the
  tank is drained through ``propulsion/tank[0]/external-flow-rate-pps``.
* Engine lag and elevator actuator are exact zero-order-hold discretisations written as FCS
  functions of ``simulation/dt`` (JSBSim's own lag and second-order filters are Tustin
  approximations that start from zero at ``run_ic``); both start in steady state at their
  commands on frames with ``simulation/sim-time-sec <= 0``.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from aircraft.ghame_sensors import SENSORS_FILE, generate_sensors_xml
from guidance.ghame_constants import (
    CAPTURE_AREA_M2,
    CHORD_M,
    EARTH_RADIUS_M,
    EMPTY_MASS_KG,
    FUEL_AIR_RATIO,
    FUEL_MASS_KG,
    G0_MPS2,
    GROSS_MASS_KG,
    INERTIA_ARM_M,
    INERTIA_EMPTY_KGM2,
    INERTIA_FULL_KGM2,
    S_REF_M2,
    SPAN_M,
    SURFACE_LIMIT_DEG,
    THROTTLE_MAX,
)
from guidance.tables import DeckError, Table1D
from guidance.tables import parse_deck as parse_tables
from guidance.units import FT_TO_M, LBM_TO_KG

AIRCRAFT_DIR = Path(__file__).resolve().parent
REPO_ROOT = AIRCRAFT_DIR.parent
DECK_DIR = REPO_ROOT / "aircraft" / "decks"
AERO_DECK = DECK_DIR / "ghame6_aero_deck.asc"
PROP_DECK = DECK_DIR / "ghame6_prop_deck.asc"
POLAR_DECK = DECK_DIR / "ghame3_aero_deck.asc"
MODEL_NAME = "ghame"
PLANET_DIR = AIRCRAFT_DIR / "planets"
SPHERICAL_PLANET = "spherical_fixed"

# Actuators (CADAC GHAME6 ``mact 2``): second order on every surface, limits.
ELEVATOR_WN_RPS = 50.0
ELEVATOR_ZETA = 0.7
ELEVATOR_RATE_LIMIT_DPS = 400.0
ENGINE_TAU_S = 0.1
# Ixz point-mass quadrupole arm (m): any value works; 5 m keeps the weights moderate.
IXZ_ARM_M = 5.0

# Exact unit factors (only where JSBSim has no unit attribute: inside functions).
M_TO_FT = 1.0 / FT_TO_M
KG_TO_LB = 1.0 / LBM_TO_KG
G0_FTPS2 = G0_MPS2 * M_TO_FT
CAPTURE_AREA_FT2 = CAPTURE_AREA_M2 * M_TO_FT**2

# property of the first-frame test used by the FCS states (true during run_ic / after reset)
INIT_CONDITION = "<le> <property>simulation/sim-time-sec</property> <value>0</value> </le>"


# ============================================================================================
# Deck parser
# ============================================================================================


@dataclass(frozen=True)
class DeckTable:
    """One deck table in the shape the XML writer wants (a view of guidance.tables' tables).

    Attributes
    ----------
    name : str
        Table name, e.g. ``"cl0_vs_alpha_mach"``.
    comment : str
        The text after ``//`` on the size line ('' if none).
    x1 : tuple of float
        First-variable breakpoints (rows), shape (n1,).
    x2 : tuple of float or None
        Second-variable breakpoints (columns), shape (n2,); None for a 1-D table.
    values : tuple of tuple of float
        Table values, shape (n1, n2) for 2-D tables, (n1, 1) for 1-D tables.
    """

    name: str
    comment: str
    x1: tuple[float, ...]
    x2: tuple[float, ...] | None
    values: tuple[tuple[float, ...], ...]


def parse_deck_text(text: str, source: str = "<deck>") -> dict[str, DeckTable]:
    """Parse a CADAC deck with the project's one deck parser, :func:`guidance.tables.parse_deck`.

    Raises
    ------
    DeckError
        On any deviation from the deck format.
    """
    out: dict[str, DeckTable] = {}
    for name, t in parse_tables(text, source).items():
        if isinstance(t, Table1D):
            out[name] = DeckTable(name, t.comment, t.x, None, tuple((v,) for v in t.y))
        else:
            out[name] = DeckTable(name, t.comment, t.x1, t.x2, t.z)
    return out


def parse_deck(path: Path) -> dict[str, DeckTable]:
    """Parse a CADAC deck file; see `parse_deck_text`."""
    path = Path(path)
    return parse_deck_text(path.read_text(encoding="utf-8"), source=str(path))


# ============================================================================================
# XML writer helpers
# ============================================================================================


def _num(x: float) -> str:
    """Shortest round-trip text of a number ('1693.15', '-0.03575', '2.5e-05')."""
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


def _table_lines(table: DeckTable, row_property: str, column_property: str) -> list[str]:
    """A JSBSim 2-D ``<table>`` (rows = first deck variable, columns = second), unindented."""
    if table.x2 is None:
        raise DeckError(f"table {table.name}: expected a 2-D table")
    cells = [[""] + [_num(m) for m in table.x2]]
    cells += [
        [_num(a)] + [_num(v) for v in row] for a, row in zip(table.x1, table.values, strict=True)
    ]
    widths = [max(len(r[c]) for r in cells) for c in range(len(cells[0]))]
    data = ["    " + "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    return [
        f"<table> <!-- {table.name}: {table.comment} -->" if table.comment else "<table>",
        f'  <independentVar lookup="row">{row_property}</independentVar>',
        f'  <independentVar lookup="column">{column_property}</independentVar>',
        "  <tableData>",
        *data,
        "  </tableData>",
        "</table>",
    ]


def _table_xml(table: DeckTable, row_property: str, column_property: str, indent: str) -> str:
    return _indent_lines(_table_lines(table, row_property, column_property), indent)


def _indent_lines(lines: list[str], prefix: str) -> str:
    return "\n".join(prefix + line if line else line for line in lines)


def _wrap(tag: str, parts: list[list[str]]) -> list[str]:
    return [f"<{tag}>", *("  " + line for part in parts for line in part), f"</{tag}>"]


def _prop(name: str) -> str:
    return f"<property>{name}</property>"


# ============================================================================================
# Sections
# ============================================================================================

ALPHA = "aero/alpha-deg"
BETA = "aero/beta-deg"
MACH = "velocities/mach"
DE = "fcs/elevator-pos-deg"
DA = "fcs/left-aileron-pos-deg"
DR = "fcs/rudder-pos-deg"
THROTTLE = "ghame/throttle-pos"
PCT_FULL = "propulsion/tank[0]/pct-full"
DEV = "ghame/deviation"
ATM = "ghame/atmosphere"
DENSITY_FACTOR = f"{ATM}/density-factor"
QBAR = "ghame/aero/qbar-psf"  # the dynamic pressure flown (density factor included)
SIM_TIME = "simulation/sim-time-sec"
DENSITY_INPUTS = (
    f"{DEV}/drho",
    *(f"{DEV}/{d}-drift-per-s" for d in ("drho", "dct")),
    *(f"{ATM}/{n}" for n in ("reference-altitude-m", "density-gradient-per-km",
                            "density-wave-amplitude", "density-wavelength-km")),
)  # fmt: skip


def _one_plus(deviation: str) -> str:
    """``1 + d + drift t``: a deviation of (7) drifting linearly in the simulation time."""
    return (
        f"<sum> <value>1</value> {_prop(f'{DEV}/{deviation}')} "
        f"<product> {_prop(f'{DEV}/{deviation}-drift-per-s')} {_prop(SIM_TIME)} </product> </sum>"
    )


def _density_factor() -> str:
    """``1 + drho(h, t)``: drift, gradient and wave at the frame's altitude (propulsion)."""
    dh_km = (
        f"<quotient> <difference> {_prop('position/h-sl-meters')} "
        f"{_prop(f'{ATM}/reference-altitude-m')} </difference> <value>1000</value> </quotient>"
    )
    amp, wl = _prop(f"{ATM}/density-wave-amplitude"), _prop(f"{ATM}/density-wavelength-km")
    return f"""\
    <function name="{DENSITY_FACTOR}">
      <description>1 + drho(h, t): drho + drift t + gradient dh + amplitude sin(2 pi dh /
        wavelength), dh = h - reference altitude in km (no wave when the amplitude is 0 or the
        wavelength is not positive)</description>
      <sum>
        {_one_plus("drho")}
        <product> {_prop(f"{ATM}/density-gradient-per-km")} {dh_km} </product>
        <ifthen>
          <and> <nq> {amp} <value>0</value> </nq> <gt> {wl} <value>0</value> </gt> </and>
          <product> {amp} <sin> <quotient> <product> <value>{_num(2.0 * math.pi)}</value>
            {dh_km} </product> {wl} </quotient> </sin> </product>
          <value>0</value>
        </ifthen>
      </sum>
    </function>"""


def _header() -> str:
    phi_max, tau = _num(THROTTLE_MAX), _num(ENGINE_TAU_S)
    return f"""\
<?xml version="1.0"?>
<!--
  GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
  Source: aircraft/decks/ghame6_aero_deck.asc, ghame6_prop_deck.asc (P. H. Zipfel, CADAC
  GHAME6 decks, from White & Sofge (eds.), Handbook of Intelligent Control, ch. 11, 1992;
  MIT licence) and the constants of shared/vehicle/README.md.

  Loading: FGFDMExec(root_dir=<repo>/aircraft), set_aircraft_path("."), load_model("ghame").

  Conventions
  * Tables are 2-D JSBSim tables, rows alpha (aero/alpha-deg), columns Mach (velocities/mach),
    throttle phi for the specific impulse. JSBSim's 2-D lookup (FGTable) is linear in each
    variable and clamps both interpolation factors to [0, 1]: outside the table range it holds
    the end values (no extrapolation), at both ends of both variables - like CADAC above the
    upper end. Only the table lookups clamp; the build-up terms (cla*alpha, ...) stay linear.
  * Angles in the build-up are in degrees (alpha, beta, surface deflections), body rates in
    rad/s with the damping terms multiplied by b/2V (aero/bi2vel) or cbar/2V (aero/ci2vel).
  * Forces: C_D, C_Y, C_L are stability-axis coefficients (shared/vehicle/README.md), applied in
    JSBSim's stability frame. Moments C_l, C_m, C_n in body axes about the CG (AERORP = CG).
  * Thrust acts along body x through the CG (external force "thrust").

  Property interface (all default 0 unless noted)
    ghame/throttle-cmd          fuel equivalence ratio phi command, clipped to [0, {phi_max}]
    ghame/engine-tau-s          engine lag time constant, s (default {tau}; <= 0: no lag)
    ghame/throttle-pos          lagged phi used by the thrust law (output)
    fcs/elevator-cmd-deg        elevator command, deg -> fcs/elevator-pos-deg
    fcs/aileron-cmd-deg         aileron command, deg  -> fcs/left-aileron-pos-deg
    fcs/rudder-cmd-deg          rudder command, deg   -> fcs/rudder-pos-deg
    ghame/deviation/dcl         lift coefficient deviation: C_L * (1 + dcl(t))
    ghame/deviation/dcd         drag coefficient deviation: C_D * (1 + dcd(t))
    ghame/deviation/dct         thrust coefficient deviation: C_T * (1 + dct(t)) (thrust, fuel flow)
    ghame/deviation/drho        density deviation: rho_JSBSim * (1 + drho(h, t)) (see below)
    ghame/deviation/<d>-drift-per-s  drift of each of the four: d(t) = d + drift * sim-time-sec
    ghame/atmosphere/reference-altitude-m, density-gradient-per-km, density-wave-amplitude,
                                density-wavelength-km: drho(h, t) = drho(t) + gradient dh
                                + amplitude sin(2 pi dh / wavelength), dh = (h - reference) in km
    ghame/atmosphere/density-factor   1 + drho(h, t) (output)
    ghame/aero/qbar-psf         the dynamic pressure flown: aero/qbar-psf * density-factor (output)
    ghame/aero/cd, cl, cy, cll, cm, cln   coefficients as applied (deviations included)
    ghame/propulsion/ct, isp-s, thrust-lbf, fuel-flow-pps   thrust law terms (lbf, lbm/s)
    ghame/aero/ghame3-polar     1: lift and drag from the GHAME3 point-mass polar (the guidance
                                model's C_L(alpha, M), C_D(C_L, M); no elevator lift), 0 (default):
                                the GHAME6 6-DoF tables. Moments always come from GHAME6.
    ghame/mismatch/elevator-effectiveness  factor on the cmde and clde terms (default 1)
    ghame/mismatch/isp-scale    factor on Isp (default 1): thrust scales, fuel flow T/Isp does not
    inertia/pointmass-weight-lbs[4..10]  inertia-scale point masses (harness-set, default 0):
                                +w_x at (+-{_num(INERTIA_ARM_M)}, 0, 0) m, +w_y at (0, +-a, 0),
                                +w_z at (0, 0, +-a), -2 (w_x + w_y + w_z) at the CG: zero net
                                mass and first moment; adds 2 a^2 (w_y + w_z), 2 a^2 (w_x + w_z),
                                2 a^2 (w_x + w_y) to Ixx, Iyy, Izz.
  Planet: the default is JSBSim's WGS84 rotating Earth (J2 gravity). planets/{SPHERICAL_PLANET}.xml
  is the point-mass model's Earth (sphere of radius {_num(EARTH_RADIUS_M)} m, no rotation,
  GM = g0 R^2); load it with load_planet() and set simulation/gravity-model = 0 (GM/r^2).
  Density deviation: a factor on the density where the aircraft uses it, not an override. The
  aircraft flies rho = atmosphere/rho-slugs_ft3 * ghame/atmosphere/density-factor: the thrust law
  multiplies by the factor, and the aerodynamic axes use ghame/aero/qbar-psf = aero/qbar-psf *
  factor (JSBSim's own aero/qbar-psf and atmosphere/rho-slugs_ft3 stay those of its atmosphere).
  The factor is a propulsion-section function of the current frame's altitude and time, so the
  deviation has no frame lag; the Mach number does not see it. atmosphere/override/density is
  left alone (JSBSim 1.3 reads it as soon as the property exists, even during run_ic, and its
  atmosphere runs before the systems: a system-computed override would be one frame old and a
  trap at the first run_ic); a user may still set it, the factor then multiplies the override.
  Initialisation: the engine lag and the elevator actuator start at their (limited) commands on
  every frame with simulation/sim-time-sec <= 0 (run_ic, reset), i.e. in steady state.
-->
<fdm_config name="GHAME" version="2.0" release="ALPHA"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author>Generated by aircraft/build_ghame.py</author>
    <description>GHAME (Generic Hypersonic Aerodynamic Model Example), 6-DoF aero and
      air-breathing propulsion from the CADAC GHAME6 decks</description>
    <reference refID="CADAC-GHAME6" author="P. H. Zipfel"
      title="Modeling and Simulation of Aerospace Vehicle Dynamics (CADAC GHAME6 decks)"
      date="2007"/>
    <reference refID="HIC-ch11" author="D. A. White, D. A. Sofge (eds.)"
      title="Handbook of Intelligent Control, ch. 11" date="1992"/>
  </fileheader>
"""


def _metrics() -> str:
    return f"""\
  <metrics>
    <wingarea unit="M2"> {_num(S_REF_M2)} </wingarea>
    <wingspan unit="M"> {_num(SPAN_M)} </wingspan>
    <chord unit="M"> {_num(CHORD_M)} </chord>
    <!-- Structural frame: origin at the CG. The deck moments are about the CG. -->
    <location name="AERORP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="VRP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>
"""


def ixz_pointmass_full_kg() -> float:
    """Weight w (kg) of each quadrupole point mass at full fuel: -4 w a^2 = dJ13.

    The quadrupole adds ``integral(x z dm) = 4 w a^2`` and so ``-4 w a^2`` to the tensor
    element J13, which is what ``INERTIA_*_KGM2`` give (CADAC's sign).
    """
    d_j13 = INERTIA_FULL_KGM2[3] - INERTIA_EMPTY_KGM2[3]
    return -d_j13 / (4.0 * IXZ_ARM_M**2)


def _mass_balance() -> str:
    ixx, iyy, izz, j13 = INERTIA_EMPTY_KGM2
    full = ", ".join(_num(v) for v in INERTIA_FULL_KGM2)
    a = _num(IXZ_ARM_M)
    corners = [("ixz-pp", a, a), ("ixz-mm", f"-{a}", f"-{a}"), ("ixz-pm", a, f"-{a}"),
               ("ixz-mp", f"-{a}", a)]  # fmt: skip
    b = _num(INERTIA_ARM_M)
    points = [(name, x, "0", z) for name, x, z in corners] + [
        ("iscale-xp", b, "0", "0"), ("iscale-xm", f"-{b}", "0", "0"),
        ("iscale-yp", "0", b, "0"), ("iscale-ym", "0", f"-{b}", "0"),
        ("iscale-zp", "0", "0", b), ("iscale-zm", "0", "0", f"-{b}"),
        ("iscale-cg", "0", "0", "0"),
    ]  # fmt: skip
    pointmasses = "\n".join(
        f"""\
    <pointmass name="{name}">
      <weight unit="KG"> 0 </weight>
      <location unit="M"> <x> {x} </x> <y> {y} </y> <z> {z} </z> </location>
    </pointmass>"""
        for name, x, y, z in points
    )
    return f"""\
  <!--
    Mass and inertia. Empty (burn-out) vehicle here; the fuel tank (propulsion) adds the fuel
    mass and, through its FUNCTION grain, fill_fraction * (I_full - I_empty) to Ixx, Iyy, Izz.
    The four point masses below form a massless quadrupole at (+-{a}, 0, +-{a}) m: weights
    +w, +w (ixz-pp, ixz-mm) and -w, -w (ixz-pm, ixz-mp), set every frame by the flight control
    section to w = -fill_fraction * dJ13 / (4 a^2) ({_num(ixz_pointmass_full_kg())} kg at full
    fuel). They add nothing to the mass, the CG, Ixx, Iyy or Izz and exactly -4 w a^2 to the
    tensor element J13, so the total follows the README's linear law at every fill level (full:
    Ixx, Iyy, Izz, J13 = {full} kg m2). Match, JSBSim vs README (JSBSim converts KG*M2 with
    1/1.35594 instead of the exact 1/1.3558179): Ixx, Iyy, Izz -9.0e-5 at full, half and empty
    fuel; Ixz -5.7e-5,
    -7.0e-5, -9.0e-5; mass and CG exact.
    Product of inertia: CADAC's GHAME6 puts +{_num(INERTIA_FULL_KGM2[3])} kg m2 in its tensor
    element J13 (IBBB0, propulsion.cpp) and uses the tensor as it is in w' = I^-1 (M - w x I w);
    the aircraft matches it. negated_crossproduct_inertia="false": ixz = +integral(x z dm), which
    JSBSim enters as J(1,3) = -ixz (also the property inertia/ixz-slugs_ft2 with the opposite
    sign of ixz); so ixz = -J13 here.
  -->
  <mass_balance negated_crossproduct_inertia="false">
    <ixx unit="KG*M2"> {_num(ixx)} </ixx>
    <iyy unit="KG*M2"> {_num(iyy)} </iyy>
    <izz unit="KG*M2"> {_num(izz)} </izz>
    <ixy unit="KG*M2"> 0 </ixy>
    <ixz unit="KG*M2"> {_num(-j13)} </ixz>
    <iyz unit="KG*M2"> 0 </iyz>
    <emptywt unit="KG"> {_num(EMPTY_MASS_KG)} </emptywt>
    <location name="CG" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
{pointmasses}
  </mass_balance>
"""


def _ground_reactions() -> str:
    contacts = [("nose", -15, 0), ("left-aft", 10, -5), ("right-aft", 10, 5)]
    body = "\n".join(
        f"""\
    <contact type="STRUCTURE" name="{name}">
      <location unit="M"> <x> {x} </x> <y> {y} </y> <z> -3 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 1.0e7 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1.0e6 </damping_coeff>
    </contact>"""
        for name, x, y in contacts
    )
    return f"""\
  <!-- JSBSim 1.3 refuses to load an aircraft without ground_reactions. These belly contacts
       are placeholders only; the harness never flies near the ground. -->
  <ground_reactions>
{body}
  </ground_reactions>
"""


def _external_reactions() -> str:
    return """\
  <!-- Scramjet thrust: JSBSim has no scramjet engine, so the thrust law is evaluated in the
       propulsion section (ghame/propulsion/thrust-lbf) and applied here along body x through
       the CG (no moment). -->
  <external_reactions>
    <force name="thrust" frame="BODY">
      <function>
        <property>ghame/propulsion/thrust-lbf</property>
      </function>
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
      <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
    </force>
  </external_reactions>
"""


def _propulsion(prop: dict[str, DeckTable]) -> str:
    d_inertia = [f - e for f, e in zip(INERTIA_FULL_KGM2, INERTIA_EMPTY_KGM2, strict=True)]
    fill = f"<quotient> {_prop(PCT_FULL)} <value>100</value> </quotient>"
    grain = "\n".join(
        f"""\
        <{axis} unit="KG*M2">
          <function> <product> {fill} <value>{_num(d)}</value> </product> </function>
        </{axis}>"""
        for axis, d in zip(("ixx", "iyy", "izz"), d_inertia[:3], strict=True)
    )
    thrust_const = FUEL_AIR_RATIO * G0_FTPS2 * CAPTURE_AREA_FT2
    g0, a_c = _num(G0_MPS2), _num(CAPTURE_AREA_M2)
    ca = _table_xml(prop["ca_vs_alpha_mach"], ALPHA, MACH, "        ")
    decl = "\n".join(
        f'    <property persistent="true">{name}</property>' for name in DENSITY_INPUTS
    )
    spi = _table_xml(prop["spi_vs_throttle_mach"], THROTTLE, MACH, "        ")
    return f"""\
  <!--
    Propulsion: one fuel tank (no engine element). The functions below run at the start of
    JSBSim's propulsion model each frame (after the atmosphere and the alpha/Mach/airspeed
    update, before aerodynamics and external forces), so the thrust applied in a frame uses that
    frame's state:
      T    = Isp(phi, M) * 0.029 * phi * g0 * rho * V * C_T(alpha, M) * A_c    [lbf]
             with C_T = ca(alpha, M) * (1 + dct(t)), g0 = {g0} m/s2, A_c = {a_c} m2,
             rho in slug/ft3 (atmosphere/rho-slugs_ft3 * {DENSITY_FACTOR}), V in ft/s
             (velocities/vt-fps);
             0.029 * g0 * A_c = {_num(thrust_const)} ft3/s2; T = 0 once the tank is dry.
      mdot = T / (g0 * Isp) [slug/s] = T / Isp [lbm/s], and 0 when Isp = 0 (phi = 0).
    The flight control section feeds -mdot to propulsion/tank[0]/external-flow-rate-pps
    (negative drains) at the next frame, so the tank is integrated by explicit Euler like the
    rest of JSBSim's state.
    The tank properties are declared first (persistent: not reset by reset_to_initial_conditions)
    so that the grain functions can bind to them while the tank is being built.
  -->
  <propulsion>
    <property persistent="true">propulsion/tank[0]/pct-full</property>
    <property persistent="true">ghame/deviation/dct</property>
{decl}
    <property value="1" persistent="true">ghame/mismatch/isp-scale</property>

    <tank type="FUEL" name="fuel">
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
      <capacity unit="KG"> {_num(FUEL_MASS_KG)} </capacity>
      <contents unit="KG"> {_num(FUEL_MASS_KG)} </contents>
      <!-- Fuel inertia increment about the CG: fill_fraction * (I_full - I_empty), kg m2. -->
      <grain_config type="FUNCTION">
{grain}
      </grain_config>
    </tank>

{_density_factor()}

    <function name="ghame/propulsion/ct">
      <description>Thrust coefficient C_T = capture area ratio ca(alpha, M) (1 + dct(t))
      </description>
      <product>
{ca}
        {_one_plus("dct")}
      </product>
    </function>

    <function name="ghame/propulsion/isp-s">
      <description>Specific impulse spi(phi, M) * isp-scale, s</description>
      <product>
{spi}
        <property>ghame/mismatch/isp-scale</property>
      </product>
    </function>

    <function name="ghame/propulsion/thrust-lbf">
      <description>Thrust T = Isp 0.029 phi g0 rho V C_T A_c, lbf</description>
      <product>
        <value>{_num(thrust_const)}</value>
        <property>ghame/propulsion/isp-s</property>
        <property>{THROTTLE}</property>
        <property>atmosphere/rho-slugs_ft3</property>
        <property>{DENSITY_FACTOR}</property>
        <property>velocities/vt-fps</property>
        <property>ghame/propulsion/ct</property>
        <ifthen>
          <gt> <property>propulsion/tank[0]/contents-lbs</property> <value>0</value> </gt>
          <value>1</value>
          <value>0</value>
        </ifthen>
      </product>
    </function>

    <function name="ghame/propulsion/fuel-flow-pps">
      <description>Fuel flow T / (g0 Isp) in lbm/s; 0 when Isp = 0 (phi = 0)</description>
      <ifthen>
        <gt> <property>ghame/propulsion/isp-s</property> <value>0</value> </gt>
        <quotient>
          <property>ghame/propulsion/thrust-lbf</property>
          <property>ghame/propulsion/isp-s</property>
        </quotient>
        <value>0</value>
      </ifthen>
    </function>
  </propulsion>
"""


def _elevator_coefficients() -> dict[str, str]:
    """Exact (zero-order-hold) discretisation of the 2nd-order actuator, as XML functions of dt.

    x = (delta - u, delta_dot); x(t + dt) = Phi(dt) x(t) with
    Phi = e^(-s dt) [[c + (s/wd) sn, sn/wd], [-(wn^2/wd) sn, c - (s/wd) sn]],
    s = zeta wn, wd = wn sqrt(1 - zeta^2), c = cos(wd dt), sn = sin(wd dt).
    """
    wn, zeta = ELEVATOR_WN_RPS, ELEVATOR_ZETA
    sigma = zeta * wn
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    dt = "<property>simulation/dt</property>"
    decay = f"<exp> <product> <value>{_num(-sigma)}</value> {dt} </product> </exp>"
    cos = f"<cos> <product> <value>{_num(wd)}</value> {dt} </product> </cos>"
    sin = f"<sin> <product> <value>{_num(wd)}</value> {dt} </product> </sin>"

    def scaled_sin(k: float) -> str:
        return f"<product> <value>{_num(k)}</value> {sin} </product>"

    return {
        "phi11": f"<product> {decay} <sum> {cos} {scaled_sin(sigma / wd)} </sum> </product>",
        "phi12": f"<product> {decay} {scaled_sin(1.0 / wd)} </product>",
        "phi21": f"<product> {decay} {scaled_sin(-wn * wn / wd)} </product>",
        "phi22": f"<product> {decay} <difference> {cos} {scaled_sin(sigma / wd)} </difference>"
        " </product>",
    }


SURFACES = (  # name, command property, position property
    ("elevator", "fcs/elevator-cmd-deg", DE),
    ("aileron", "fcs/aileron-cmd-deg", DA),
    ("rudder", "fcs/rudder-cmd-deg", DR),
)


def _actuators() -> str:
    """CADAC's second-order actuator (``mact 2``) on every surface, one channel each."""
    lim = _num(SURFACE_LIMIT_DEG)
    rate = _num(ELEVATOR_RATE_LIMIT_DPS)
    wn, zeta = _num(ELEVATOR_WN_RPS), _num(ELEVATOR_ZETA)
    coeff = _elevator_coefficients()
    coeff_xml = "\n".join(
        f"""\
      <fcs_function name="ghame/actuator/{name}">
        <function> {expr} </function>
      </fcs_function>"""
        for name, expr in coeff.items()
    )
    step = f"<product> <value>{rate}</value> <property>simulation/dt</property> </product>"
    channels = []
    for i, (surface, cmd, pos) in enumerate(SURFACES):
        g = f"ghame/{surface}"
        u = f"<property>{g}/cmd-limited-deg</property>"
        err = f"<difference> <property>{pos}</property> {u} </difference>"
        rate_state = f"<property>{g}/rate-dps</property>"
        pos_next, rate_next = _prop(f"{g}/pos-next-deg"), _prop(f"{g}/rate-next-dps")
        phi = {k: _prop(f"ghame/actuator/{k}") for k in coeff}
        channels.append(f"""\
    <channel name="{surface.capitalize()} actuator">
      <pure_gain name="{g}/cmd-limited-deg">
        <input>{cmd}</input>
        <gain>1</gain>
        <clipto> <min>-{lim}</min> <max>{lim}</max> </clipto>
      </pure_gain>
{coeff_xml if i == 0 else ""}
      <fcs_function name="{g}/pos-next-deg">
        <function>
          <ifthen>
            {INIT_CONDITION}
            {u}
            <max>
              <difference> <property>{pos}</property> {step} </difference>
              <min>
                <sum> <property>{pos}</property> {step} </sum>
                <sum>
                  {u}
                  <product> {phi["phi11"]} {err} </product>
                  <product> {phi["phi12"]} {rate_state} </product>
                </sum>
              </min>
            </max>
          </ifthen>
        </function>
        <clipto> <min>-{lim}</min> <max>{lim}</max> </clipto>
      </fcs_function>
      <fcs_function name="{g}/rate-next-dps">
        <function>
          <ifthen>
            {INIT_CONDITION}
            <value>0</value>
            <sum>
              <product> {phi["phi21"]} {err} </product>
              <product> {phi["phi22"]} {rate_state} </product>
            </sum>
          </ifthen>
        </function>
        <clipto> <min>-{rate}</min> <max>{rate}</max> </clipto>
      </fcs_function>
      <fcs_function name="{g}/rate-dps">
        <function>
          <ifthen>
            <or>
              <and> <ge> {pos_next} <value>{lim}</value> </ge>
                    <gt> {rate_next} <value>0</value> </gt> </and>
              <and> <le> {pos_next} <value>-{lim}</value> </le>
                    <lt> {rate_next} <value>0</value> </lt> </and>
            </or>
            <value>0</value>
            {rate_next}
          </ifthen>
        </function>
      </fcs_function>
      <pure_gain name="{g}/pos-deg">
        <input>{g}/pos-next-deg</input>
        <gain>1</gain>
        <output>{pos}</output>
      </pure_gain>
    </channel>""")
    head = f"""\
    <!-- Surface actuators (CADAC GHAME6 mact 2, the same on all three surfaces): second order,
         wn {wn} rad/s, zeta {zeta}, +-{lim} deg, {rate} deg/s.
         States delta (fcs/*-pos-deg) and delta_dot (ghame/<surface>/rate-dps) advance by the
         exact zero-order-hold solution of the linear actuator over the frame (any dt), then
         the limits act inside the loop: the position step is limited to {rate} deg/s * dt and
         to +-{lim} deg, the rate to +-{rate} deg/s and to 0 when pushing against a position
         stop. Every frame with simulation/sim-time-sec <= 0 starts them at the command. -->"""
    return "\n".join([head, *channels])


def _flight_control() -> str:
    w_full_lb = ixz_pointmass_full_kg() * KG_TO_LB
    phi_max = _num(THROTTLE_MAX)
    return f"""\
  <flight_control name="GHAME FCS">
    <property>ghame/throttle-cmd</property>
    <property value="{_num(ENGINE_TAU_S)}" persistent="true">ghame/engine-tau-s</property>
    <property>fcs/elevator-cmd-deg</property>
    <property>fcs/aileron-cmd-deg</property>
    <property>fcs/rudder-cmd-deg</property>

    <!-- Engine: phi = first-order lag of the command clipped to [0, {phi_max}], exact for a
         command held over the frame: phi <- u + (phi - u) exp(-dt / tau). tau <= 0: no lag. -->
    <channel name="Engine">
      <pure_gain name="ghame/throttle-cmd-limited">
        <input>ghame/throttle-cmd</input>
        <gain>1</gain>
        <clipto> <min>0</min> <max>{_num(THROTTLE_MAX)}</max> </clipto>
      </pure_gain>
      <fcs_function name="{THROTTLE}">
        <function>
          <ifthen>
            <or> {INIT_CONDITION}
                 <le> <property>ghame/engine-tau-s</property> <value>0</value> </le> </or>
            <property>ghame/throttle-cmd-limited</property>
            <sum>
              <property>ghame/throttle-cmd-limited</property>
              <product>
                <difference> <property>{THROTTLE}</property>
                             <property>ghame/throttle-cmd-limited</property> </difference>
                <exp> <quotient> <product> <value>-1</value> <property>simulation/dt</property>
                      </product> <property>ghame/engine-tau-s</property> </quotient> </exp>
              </product>
            </sum>
          </ifthen>
        </function>
      </fcs_function>
    </channel>

    <!-- Fuel: drain the tank by the fuel flow of the previous frame (explicit Euler), and keep
         the Ixz point-mass quadrupole (mass_balance) at fill_fraction * dIxz. -->
    <channel name="Fuel and inertia">
      <pure_gain name="ghame/propulsion/tank-flow-pps">
        <input>ghame/propulsion/fuel-flow-pps</input>
        <gain>-1</gain>
        <output>propulsion/tank[0]/external-flow-rate-pps</output>
      </pure_gain>
      <fcs_function name="ghame/inertia/ixz-pointmass-lbs">
        <function>
          <product>
            <quotient> {_prop(PCT_FULL)} <value>100</value> </quotient>
            <value>{_num(w_full_lb)}</value>
          </product>
        </function>
        <output>inertia/pointmass-weight-lbs[0]</output>
        <output>inertia/pointmass-weight-lbs[1]</output>
      </fcs_function>
      <pure_gain name="ghame/inertia/ixz-pointmass-negative-lbs">
        <input>ghame/inertia/ixz-pointmass-lbs</input>
        <gain>-1</gain>
        <output>inertia/pointmass-weight-lbs[2]</output>
        <output>inertia/pointmass-weight-lbs[3]</output>
      </pure_gain>
    </channel>

{_actuators()}
  </flight_control>
"""


def _coefficient(
    name: str,
    description: str,
    terms: list[tuple[str, tuple[str, ...]]],
    aero: dict[str, DeckTable],
    deviation: str | None = None,
) -> str:
    """A coefficient function ``sum(table(alpha, M) * factors) [* (1 + deviation)]``."""
    parts = []
    for table_name, factors in terms:
        table = _table_lines(aero[f"{table_name}_vs_alpha_mach"], ALPHA, MACH)
        parts.append(_wrap("product", [table, list(factors)]) if factors else table)
    expr = parts[0] if len(parts) == 1 else _wrap("sum", parts)
    if deviation:
        expr = _wrap("product", [expr, [f"<sum> <value>1</value> {_prop(deviation)} </sum>"]])
    lines = [
        f'<function name="ghame/aero/{name}">',
        f"  <description>{description}</description>",
        *("  " + line for line in expr),
        "</function>",
    ]
    return _indent_lines(lines, "    ")


def _mach_table_lines(table: DeckTable) -> list[str]:
    """A JSBSim 1-D ``<table>`` in Mach from a GHAME3 ``1DIM`` deck table, unindented."""
    if table.x2 is not None:
        raise DeckError(f"table {table.name}: expected a 1-D table")
    rows = [(_num(x), _num(row[0])) for x, row in zip(table.x1, table.values, strict=True)]
    width = max(len(x) for x, _ in rows)
    return [
        f"<table> <!-- {table.name} -->",
        f"  <independentVar>{MACH}</independentVar>",
        "  <tableData>",
        *(f"    {x.rjust(width)}  {v}" for x, v in rows),
        "  </tableData>",
        "</table>",
    ]


def _polar_functions(polar: dict[str, DeckTable]) -> str:
    """GHAME3 polar: C_L* = cla0(M) + cla(M) alpha, C_D* = cd0(M) + ckk(M) (C_L* - cl0(M))^2."""

    def t(name: str) -> list[str]:
        return _mach_table_lines(polar[f"{name}_vs_mach"])

    cl3 = _wrap("sum", [t("cla0"), _wrap("product", [t("cla"), [_prop(ALPHA)]])])
    excess = _wrap("difference", [[_prop("ghame/aero/cl-ghame3")], t("cl0")])
    cd3 = _wrap(
        "sum",
        [t("cd0"), _wrap("product", [t("ckk"), _wrap("pow", [excess, ["<value>2</value>"]])])],
    )
    out = []
    for name, desc, expr in (
        ("cl-ghame3", "GHAME3 polar C_L* = cla0 + cla alpha (no deviation)", cl3),
        ("cd-ghame3", "GHAME3 polar C_D* = cd0 + ckk (C_L* - cl0)^2 (no deviation)", cd3),
    ):
        lines = [
            f'<function name="ghame/aero/{name}">',
            f"  <description>{desc}</description>",
            *("  " + line for line in expr),
            "</function>",
        ]
        out.append(_indent_lines(lines, "    "))
    return "\n".join(out)


def _switched(name: str, description: str, polar: str, six: str, deviation: str) -> str:
    """``(ghame3-polar ? polar : six) * (1 + deviation)``."""
    return f"""\
    <function name="ghame/aero/{name}">
      <description>{description}</description>
      <product>
        <ifthen>
          <eq> {_prop("ghame/aero/ghame3-polar")} <value>1</value> </eq>
          {_prop(polar)}
          {_prop(six)}
        </ifthen>
        {_one_plus(deviation)}
      </product>
    </function>"""


def _aerodynamics(aero: dict[str, DeckTable], polar: dict[str, DeckTable]) -> str:
    alpha, beta = _prop(ALPHA), _prop(BETA)
    de, da, dr = _prop(DE), _prop(DA), _prop(DR)
    eff = _prop("ghame/mismatch/elevator-effectiveness")
    p_b = (_prop("velocities/p-aero-rad_sec"), _prop("aero/bi2vel"))
    r_b = (_prop("velocities/r-aero-rad_sec"), _prop("aero/bi2vel"))
    q_c = (_prop("velocities/q-aero-rad_sec"), _prop("aero/ci2vel"))
    coefficients = [
        _coefficient(
            "cd-ghame6",
            "GHAME6 C_D = cd0 + cda alpha (no deviation), stability axes",
            [("cd0", ()), ("cda", (alpha,))],
            aero,
        ),
        _coefficient(
            "cl-ghame6",
            "GHAME6 C_L = cl0 + cla alpha + clde de eff (no deviation), stability axes",
            [("cl0", ()), ("cla", (alpha,)), ("clde", (de, eff))],
            aero,
        ),
        _polar_functions(polar),
        _switched(
            "cd",
            "C_D = (GHAME3 polar or GHAME6) (1 + dcd), stability axes",
            "ghame/aero/cd-ghame3",
            "ghame/aero/cd-ghame6",
            "dcd",
        ),
        _switched(
            "cl",
            "C_L = (GHAME3 polar or GHAME6) (1 + dcl), stability axes",
            "ghame/aero/cl-ghame3",
            "ghame/aero/cl-ghame6",
            "dcl",
        ),
        _coefficient(
            "cy",
            "C_Y = cyb beta + cyda da + cydr dr, stability axes",
            [("cyb", (beta,)), ("cyda", (da,)), ("cydr", (dr,))],
            aero,
        ),
        _coefficient(
            "cll",
            "C_l = cllb beta + cllda da + clldr dr + (cllp p + cllr r) b/2V, body axes",
            [
                ("cllb", (beta,)),
                ("cllda", (da,)),
                ("clldr", (dr,)),
                ("cllp", p_b),
                ("cllr", r_b),
            ],  # fmt: skip
            aero,
        ),
        _coefficient(
            "cm",
            "C_m = cm0 + cma alpha + cmde de eff + cmq q cbar/2V, body axes",
            [("cm0", ()), ("cma", (alpha,)), ("cmde", (de, eff)), ("cmq", q_c)],
            aero,
        ),
        _coefficient(
            "cln",
            "C_n = clnb beta + clnda da + clndr dr + (clnp p + clnr r) b/2V, body axes",
            [
                ("clnb", (beta,)),
                ("clnda", (da,)),
                ("clndr", (dr,)),
                ("clnp", p_b),
                ("clnr", r_b),
            ],  # fmt: skip
            aero,
        ),
    ]
    qs = f"{_prop(QBAR)} <property>metrics/Sw-sqft</property>"
    drift_decl = "\n".join(
        f'    <property persistent="true">{DEV}/{d}-drift-per-s</property>' for d in ("dcl", "dcd")
    )
    axes = [
        # JSBSim's stability frame takes drag positive aft and lift positive up on X and Z.
        ("X", "STABILITY", "aero/force/drag-lbf", "drag qbar S C_D (positive aft)", "cd", ""),
        ("Y", "STABILITY", "aero/force/side-lbf", "side force qbar S C_Y", "cy", ""),
        ("Z", "STABILITY", "aero/force/lift-lbf", "lift qbar S C_L (positive up)", "cl", ""),
        ("ROLL", "BODY", "aero/moment/roll-lbsft", "qbar S b C_l", "cll",
         "<property>metrics/bw-ft</property> "),
        ("PITCH", "BODY", "aero/moment/pitch-lbsft", "qbar S cbar C_m", "cm",
         "<property>metrics/cbarw-ft</property> "),
        ("YAW", "BODY", "aero/moment/yaw-lbsft", "qbar S b C_n", "cln",
         "<property>metrics/bw-ft</property> "),
    ]  # fmt: skip
    axes_xml = "\n".join(
        f"""\
    <axis name="{axis}" frame="{frame}">
      <function name="{fname}">
        <description>{desc}</description>
        <product> {qs} {length}{_prop("ghame/aero/" + coef)} </product>
      </function>
    </axis>"""
        for axis, frame, fname, desc, coef, length in axes
    )
    return f"""\
  <!--
    Aerodynamics (shared/vehicle/README.md, 6-DoF model; alpha, beta, deflections in deg,
    p, q, r in rad/s). The coefficient functions run first in each frame (JSBSim evaluates an
    aerodynamics section's own functions before its axes) and include the deviations; the axes
    only multiply by qbar S (and b or cbar), with the qbar flown ({QBAR}: JSBSim's qbar times the
    density factor of the propulsion section).
  -->
  <aerodynamics>
    <property persistent="true">ghame/deviation/dcl</property>
    <property persistent="true">ghame/deviation/dcd</property>
    <property persistent="true">ghame/aero/ghame3-polar</property>
    <property value="1" persistent="true">ghame/mismatch/elevator-effectiveness</property>
{drift_decl}

    <function name="{QBAR}">
      <description>Dynamic pressure flown: qbar * (1 + drho(h, t)), psf</description>
      <product> {_prop("aero/qbar-psf")} {_prop(DENSITY_FACTOR)} </product>
    </function>

{chr(10).join(coefficients)}

{axes_xml}
  </aerodynamics>
"""


# ============================================================================================
# Autopilot system (systems/autopilot.xml)
# ============================================================================================

AP = "ghame/ap"
# An elevator within this of its stop counts as at the stop (the actuator clips to it exactly).
STOP_TOL_DEG = 1e-6
AUTOPILOT_FILE = "autopilot"
# Gains and commands the harness (or a JSBSim script) writes once per guidance step.
AP_INPUTS = (
    ("engage", "1: the autopilot drives fcs/{elevator,aileron,rudder}-cmd-deg; 0 (default): free"),
    ("alpha-target-rad", "alpha command of the guidance step, rad"),
    ("alpha-rate-rps", "slew rate of the alpha command toward the target, rad/s (<= 0: a step)"),
    ("de-ff-deg", "elevator feedforward: nominal trim at the commanded alpha, deg"),
    ("k-alpha", "proportional gain on the alpha error, deg/rad"),
    ("k-q", "pitch-rate damping gain, deg/(rad/s)"),
    ("k-i", "integral gain, deg/(rad s)"),
    ("integral-init-rad-s", "integrator state on the initialisation frame (run_ic), rad s"),
    ("k-phi", "roll-angle gain, deg/rad"),
    ("k-p", "roll-rate gain, deg/(rad/s)"),
    ("k-r", "yaw-rate gain, deg/(rad/s)"),
    ("k-beta", "sideslip gain, deg/rad"),
    ("departure-alpha-rad", "departure limit on |alpha|, rad (<= 0, the default: off)"),
    ("departure-rate-rps", "departure limit on |p|, |q|, |r|, rad/s (<= 0, the default: off)"),
)


# The ground-contact channel runs only below this altitude (and on initialisation frames): no
# contact is possible within two frames from above it (2 km is 0.67 s at 3 km/s straight down).
GROUND_CHECK_BELOW_M = 2000.0


def _ground_latch() -> str:
    """The channel latching the first ground contact (h <= 0 or a belly-contact force).

    In a frame the systems see this frame's altitude and the previous frame's gear force: a gear
    force dates the contact one frame back (the previous frame's time and altitudes). The
    channel runs only near the ground (``{AP}/ground-check-on``, computed in the statistics
    channel): the latch costs nothing at altitude.
    """
    init, t = INIT_CONDITION, _prop("simulation/sim-time-sec")
    contact = f"<eq> {_prop(f'{AP}/ground-contact')} <value>1</value> </eq>"
    gear = f"<nq> {_prop('forces/fbz-gear-lbs')} <value>0</value> </nq>"
    below = f"<le> {_prop('position/h-sl-meters')} <value>0</value> </le>"
    h, h1, h2 = (_prop(n) for n in ("position/h-sl-meters", f"{AP}/h-last-m", f"{AP}/h-last2-m"))

    def latch(name: str, on_gear: str, on_below: str) -> str:
        own = _prop(f"{AP}/{name}")
        return f"""\
      <fcs_function name="{AP}/{name}">
        <function>
          <ifthen> {init} <value>0</value>
            <ifthen> {contact} {own}
              <ifthen> {gear} {on_gear} <ifthen> {below} {on_below} {own} </ifthen> </ifthen>
            </ifthen>
          </ifthen>
        </function>
      </fcs_function>"""

    step_back = f"<difference> {t} {_prop('simulation/dt')} </difference>"
    latches = "\n".join(
        [
            latch("ground-h-m", h1, h),
            latch("ground-h-before-m", h2, h1),
            latch("ground-time-s", step_back, t),
        ]
    )
    return f"""\
  <channel name="Ground contact" execute="{AP}/ground-check-on">
{latches}
      <fcs_function name="{AP}/ground-contact">
        <function>
          <ifthen> {init} <value>0</value>
            <ifthen> {contact} <value>1</value> <or> {gear} {below} </or> </ifthen>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="{AP}/h-last2-m">
        <function> <ifthen> {init} {h} {h1} </ifthen> </function>
      </fcs_function>
      <fcs_function name="{AP}/h-last-m"> <function> {h} </function> </fcs_function>
  </channel>"""


def _gain_sum(name: str, terms: list[tuple[float, str, str]]) -> str:
    """An ``fcs_function`` ``sum(sign * gain * input)``: one component, not a gain per term.

    The arithmetic of ``pure_gain`` (input times gain) and ``summer`` (inputs added in order)
    they replace, at a third of JSBSim's per-component cost.
    """
    parts = " ".join(
        f"<product> {'<value>-1</value> ' if sign < 0 else ''}{_prop(gain)} {_prop(input_)} "
        "</product>"
        for sign, gain, input_ in terms
    )
    return f"""\
      <fcs_function name="{AP}/{name}">
        <function> <sum> {parts} </sum> </function>
      </fcs_function>"""


def _engage(name: str, ap_value: str, free: str) -> str:
    """Writes ``ap_value`` to ``free`` when engaged, else ``free`` back to itself (a switch)."""
    return f"""\
      <fcs_function name="{AP}/{name}">
        <function>
          <ifthen> <eq> {_prop(f"{AP}/engage")} <value>1</value> </eq> {_prop(ap_value)}
            {_prop(free)} </ifthen>
        </function>
        <output>{free}</output>
      </fcs_function>"""


def _autopilot_comment() -> str:
    """The header comment of ``autopilot.xml``: the inputs, the outputs and the statistics."""
    lim = _num(SURFACE_LIMIT_DEG)
    return f"""\
<!--
  GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
  Attitude autopilot of the GHAME aircraft: alpha tracking with the elevator (trim feedforward,
  PI on alpha, pitch-rate damping, conditional integration), wings level with the aileron and
  zero sideslip with the rudder. The gains are scheduled outside (aircraft/autopilot_design.py,
  once per guidance step) and written to the {AP}/k-* properties; the law itself runs here at
  the JSBSim rate. Inputs (defaults in brackets):
{chr(10).join(f"    {AP}/{n}: {d}" for n, d in AP_INPUTS)}
  Outputs: {AP}/alpha-cmd-rad (the slewed command), {AP}/elevator-deg, {AP}/aileron-deg,
  {AP}/rudder-deg, written to fcs/*-cmd-deg while engaged, and running statistics the harness
  resets per guidance step: {AP}/qbar-max-psf, {AP}/elevator-max-deg (previous frame's values),
  {AP}/alpha-error-sq-sum (sum over frames of (alpha_target - alpha)^2, rad^2),
  {AP}/elevator-stop-count (frames with the elevator at its {lim} deg stop),
  {AP}/alpha-abs-max-rad and {AP}/rate-abs-max-rps (largest |alpha| and |p|, |q|, |r|); and
  {AP}/departure-time-s, the first time |alpha| or a body rate exceeded its departure limit
  (0: not yet; reset on the initialisation frame); and the ground-contact latch (a channel that
  runs below {_num(GROUND_CHECK_BELOW_M)} m only): {AP}/ground-contact (1: touched),
  {AP}/ground-time-s, the time of the first sample (end of a frame) with the CG at or below
  sea level or a force on a belly contact (forces/fbz-gear-lbs: the previous frame's, so a
  contact is dated one frame back), with {AP}/ground-h-m and {AP}/ground-h-before-m, the
  altitude then and one frame before (for the crossing time).
-->"""


def _autopilot_pitch_channel() -> str:
    """The pitch channel: the slewed alpha command, the elevator law and its integrator."""
    lim = _num(SURFACE_LIMIT_DEG)
    dt = _prop("simulation/dt")
    target, rate = _prop(f"{AP}/alpha-target-rad"), _prop(f"{AP}/alpha-rate-rps")
    cmd, err = _prop(f"{AP}/alpha-cmd-rad"), _prop(f"{AP}/alpha-error-rad")
    step = f"<product> {rate} {dt} </product>"
    de, integral = _prop(f"{AP}/elevator-deg"), _prop(f"{AP}/integral-rad-s")
    return f"""\
  <channel name="Pitch autopilot">
      <fcs_function name="{AP}/alpha-cmd-rad">
        <function>
          <ifthen>
            <or> {INIT_CONDITION} <le> {rate} <value>0</value> </le> </or>
            {target}
            <max> <difference> {cmd} {step} </difference>
                  <min> <sum> {cmd} {step} </sum> {target} </min> </max>
          </ifthen>
        </function>
      </fcs_function>
      <summer name="{AP}/alpha-error-rad">
        <input>{AP}/alpha-cmd-rad</input>
        <input>-aero/alpha-rad</input>
      </summer>
      <fcs_function name="{AP}/elevator-deg">
        <function>
          <sum> {_prop(f"{AP}/de-ff-deg")}
            <product> {_prop(f"{AP}/k-alpha")} {err} </product>
            <product> <value>-1</value> {_prop(f"{AP}/k-q")} {_prop("velocities/q-rad_sec")}
            </product>
            <product> {_prop(f"{AP}/k-i")} {integral} </product>
          </sum>
        </function>
      </fcs_function>
      <!-- Conditional integration: hold the integral while the command is beyond the stop and
           the error would push it further (sign of K_i times the error = sign of its effect). -->
      <fcs_function name="{AP}/integral-rad-s">
        <function>
          <ifthen>
            {INIT_CONDITION}
            {_prop(f"{AP}/integral-init-rad-s")}
            <ifthen>
              <or>
                <and> <lt> {de} <value>{lim}</value> </lt>
                      <gt> {de} <value>-{lim}</value> </gt> </and>
                <nq> <gt> {de} <value>0</value> </gt>
                     <gt> <product> {err} {_prop(f"{AP}/k-i")} </product> <value>0</value> </gt>
                </nq>
              </or>
              <sum> {integral} <product> {err} {dt} </product> </sum>
              {integral}
            </ifthen>
          </ifthen>
        </function>
      </fcs_function>
{_engage("elevator-out-deg", f"{AP}/elevator-deg", "fcs/elevator-cmd-deg")}
  </channel>"""


def _autopilot_lateral_channel() -> str:
    """The lateral-directional channel: aileron and rudder laws and their engage switches."""
    return f"""\
  <channel name="Lateral-directional autopilot">
{
        _gain_sum(
            "aileron-deg",
            [(-1, f"{AP}/k-phi", "attitude/phi-rad"), (-1, f"{AP}/k-p", "velocities/p-rad_sec")],
        )
    }
{
        _gain_sum(
            "rudder-deg",
            [(1, f"{AP}/k-r", "velocities/r-rad_sec"), (1, f"{AP}/k-beta", "aero/beta-rad")],
        )
    }
{_engage("aileron-out-deg", f"{AP}/aileron-deg", "fcs/aileron-cmd-deg")}
{_engage("rudder-out-deg", f"{AP}/rudder-deg", "fcs/rudder-cmd-deg")}
  </channel>"""


def _autopilot_statistics_channel() -> str:
    """The statistics channel the harness reads once per guidance step."""
    target = _prop(f"{AP}/alpha-target-rad")
    alpha = _prop("aero/alpha-rad")
    rate_abs = (
        "<max> "
        + " ".join(f"<abs> {_prop(f'velocities/{r}-rad_sec')} </abs>" for r in "pqr")
        + " </max>"
    )
    alpha_lim, rate_lim = _prop(f"{AP}/departure-alpha-rad"), _prop(f"{AP}/departure-rate-rps")
    departed = _prop(f"{AP}/departure-time-s")
    stop = f"<value>{_num(SURFACE_LIMIT_DEG - STOP_TOL_DEG)}</value>"
    ground_ceiling = f"<value>{_num(GROUND_CHECK_BELOW_M)}</value>"
    return f"""\
  <!-- Statistics of the harness, so that it needs no Python work per frame. -->
  <channel name="Autopilot statistics">
      <fcs_function name="{AP}/qbar-max-psf">
        <function> <max> {_prop(f"{AP}/qbar-max-psf")} {_prop(QBAR)} </max>
        </function>
      </fcs_function>
      <fcs_function name="{AP}/elevator-max-deg">
        <function> <max> {_prop(f"{AP}/elevator-max-deg")} <abs> {_prop(DE)} </abs> </max>
        </function>
      </fcs_function>
      <fcs_function name="{AP}/alpha-error-sq-sum">
        <function>
          <sum> {_prop(f"{AP}/alpha-error-sq-sum")}
                <pow> <difference> {target} {_prop("aero/alpha-rad")} </difference>
                      <value>2</value> </pow> </sum>
        </function>
      </fcs_function>
      <fcs_function name="{AP}/elevator-stop-count">
        <function>
          <sum> {_prop(f"{AP}/elevator-stop-count")}
                <ge> <abs> {_prop(DE)} </abs> {stop} </ge> </sum>
        </function>
      </fcs_function>
      <fcs_function name="{AP}/alpha-abs-max-rad">
        <function> <max> {_prop(f"{AP}/alpha-abs-max-rad")} <abs> {alpha} </abs> </max>
        </function>
      </fcs_function>
      <fcs_function name="{AP}/rate-abs-max-rps">
        <function> <max> {_prop(f"{AP}/rate-abs-max-rps")} {rate_abs} </max> </function>
      </fcs_function>
      <fcs_function name="{AP}/departure-time-s">
        <function>
          <ifthen>
            <or> {INIT_CONDITION} <gt> {departed} <value>0</value> </gt> </or>
            <ifthen> {INIT_CONDITION} <value>0</value> {departed} </ifthen>
            <ifthen>
              <or>
                <and> <gt> {alpha_lim} <value>0</value> </gt>
                      <gt> <abs> {alpha} </abs> {alpha_lim} </gt> </and>
                <and> <gt> {rate_lim} <value>0</value> </gt> <gt> {rate_abs} {rate_lim} </gt> </and>
              </or>
              {_prop("simulation/sim-time-sec")}
              <value>0</value>
            </ifthen>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="{AP}/ground-check-on">
        <function>
          <or> {INIT_CONDITION}
               <lt> {_prop("position/h-sl-meters")} {ground_ceiling} </lt>
          </or>
        </function>
      </fcs_function>
  </channel>"""


def generate_autopilot_xml() -> str:
    """Return the text of ``ghame/systems/autopilot.xml``: the attitude autopilot.

    The control law of ``aircraft/autopilot_design.py`` (its docstring derives the gains)::

        alpha_c <- alpha_target approached at alpha-rate-rps (a step when <= 0)
        de = de_ff + K_a (alpha_c - alpha) - K_q q + K_i I,
        I  <- I + (alpha_c - alpha) dt unless |de| >= 20 deg and the error drives it further
        da = -(K_phi phi + K_p p),   dr = K_r r + K_beta beta

    JSBSim runs ``<system>`` channels before ``<flight_control>`` in each frame, so the
    commands reach the actuators in the frame they are computed, from the state at the end of
    the previous frame (alpha and beta) or after this frame's integration (rates, angles).
    The integrator is an explicit state (``fcs_function`` reading its own previous value) and
    not JSBSim's ``pid``: the design multiplies the integral of the error (rad s) by the
    scheduled ``K_i`` and freezes it at the elevator stop, and the harness sets the state to
    the trim at the start; ``pid`` integrates ``K_i`` times the error and has no such start.
    Each gain-and-sum and each engage switch is one ``fcs_function`` (not a ``pure_gain`` per
    term, a ``summer`` and a ``switch``): the same products and sums in the same order, so the
    same numbers, and 2.6 us less per JSBSim frame (17.4 -> 14.9 us measured, loaded machine).
    """
    decl = "\n".join(
        f'  <property value="0">{AP}/{n}</property> <!-- {d} -->' for n, d in AP_INPUTS
    )
    return f"""\
<?xml version="1.0"?>
{_autopilot_comment()}
<system name="GHAME attitude autopilot">
{decl}

{_autopilot_pitch_channel()}

{_autopilot_lateral_channel()}

{_autopilot_statistics_channel()}
{_ground_latch()}
</system>
"""


# ============================================================================================
# Stock-JSBSim script: the autopilot holding alpha (scripts/alpha_hold.xml)
# ============================================================================================

# Trimmed start of CADAC's GHAME6 runs (shared/reference/cadac_ghame6/README.md): Mach 5 at
# 20 km, level, full fuel; the script then steps the alpha command.
HOLD_H_M = 20_000.0
HOLD_V_MPS = 1475.348
HOLD_ALPHA_DEG = 4.305896
HOLD_THROTTLE = 0.674554
HOLD_STEP_DEG = 1.0
HOLD_STEP_T_S = 5.0
HOLD_END_S = 15.0
HOLD_DT_S = 0.01
HOLD_BANDWIDTH_RADPS = 4.0  # the harness's default gains ([plant] autopilot_*)
HOLD_DAMPING = 0.8


def alpha_hold_gains(alpha_deg: float = HOLD_ALPHA_DEG) -> dict[str, float]:
    """The harness's scheduled gains at the script's start, by their ``ghame/ap/*`` names.

    The schedule of ``aircraft/autopilot_design.py`` at full fuel, the README's full-fuel
    inertia and the deck's thrust.
    """
    from aircraft.autopilot_design import AttitudeAutopilot, FlightCondition, NominalTables
    from guidance.atmosphere import us76_density_sound

    rho, _, sound, _ = us76_density_sound(HOLD_H_M)
    mach = HOLD_V_MPS / sound
    prop = parse_tables(PROP_DECK.read_text(encoding="utf-8"), str(PROP_DECK))
    ca = prop["ca_vs_alpha_mach"](alpha_deg, mach)
    isp = prop["spi_vs_throttle_mach"](HOLD_THROTTLE, mach)
    thrust = isp * FUEL_AIR_RATIO * HOLD_THROTTLE * G0_MPS2 * rho * HOLD_V_MPS * ca
    thrust *= CAPTURE_AREA_M2
    ixx, iyy, izz, _ = INERTIA_FULL_KGM2
    fc = FlightCondition(
        math.radians(alpha_deg), mach, 0.5 * rho * HOLD_V_MPS**2, HOLD_V_MPS, GROSS_MASS_KG,
        ixx, iyy, izz, thrust,
    )  # fmt: skip
    ap = AttitudeAutopilot(NominalTables.load(), HOLD_BANDWIDTH_RADPS, HOLD_DAMPING, HOLD_DT_S)
    g = ap.schedule(math.radians(alpha_deg), fc)
    return {
        "de-ff-deg": g.de_ff_deg, "k-alpha": g.k_alpha, "k-q": g.k_q, "k-i": g.k_i,
        "k-phi": g.k_phi, "k-p": g.k_p, "k-r": g.k_r, "k-beta": g.k_beta,
    }  # fmt: skip


def generate_alpha_hold_xml() -> tuple[str, str]:
    """Return ``(initialize file, script)`` texts of the stock-JSBSim alpha-hold script.

    The aircraft starts at the CADAC runs' condition with the autopilot engaged from the
    initialisation frame: the elevator starts at the feedforward trim ``de_ff`` (zero nominal
    pitching moment), the integrator at 0. At ``HOLD_STEP_T_S`` the alpha command steps by
    ``HOLD_STEP_DEG`` and is slewed at 5 deg/s (the harness's default).
    """
    gains = alpha_hold_gains()
    gains = {
        "alpha-target-rad": math.radians(HOLD_ALPHA_DEG),
        "alpha-rate-rps": math.radians(5.0),
        **gains,
        "engage": 1.0,
    }
    sets = "\n".join(
        f'    <property value="{value!r}"> {AP}/{name} </property>' for name, value in gains.items()
    )
    alpha1 = math.radians(HOLD_ALPHA_DEG + HOLD_STEP_DEG)
    init = f"""\
<?xml version="1.0"?>
<!-- GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
     Start of scripts/alpha_hold.xml: CADAC GHAME6's trimmed start (Mach 5, 20 km, level,
     heading east from 0 N 0 E), wings level, full fuel. -->
<initialize name="alpha_hold_init">
  <latitude unit="DEG"> 0 </latitude>
  <longitude unit="DEG"> 0 </longitude>
  <altitude unit="M"> {_num(HOLD_H_M)} </altitude>
  <vt unit="FT/SEC"> {_num(HOLD_V_MPS * M_TO_FT)} </vt>
  <alpha unit="DEG"> {_num(HOLD_ALPHA_DEG)} </alpha>
  <beta unit="DEG"> 0 </beta>
  <gamma unit="DEG"> 0 </gamma>
  <phi unit="DEG"> 0 </phi>
  <psi unit="DEG"> 90 </psi>
</initialize>
"""
    script = f"""\
<?xml version="1.0"?>
<!-- GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
     The GHAME autopilot (ghame/systems/{AUTOPILOT_FILE}.xml) holding alpha in stock JSBSim:
       JSBSim with root <repo>/aircraft and script ghame/scripts/alpha_hold.xml,
     or from Python: FGFDMExec("<repo>/aircraft"), set_aircraft_path("."),
     load_script("ghame/scripts/alpha_hold.xml"), then run() until it returns False.
     Gains: the harness's schedule (w {_num(HOLD_BANDWIDTH_RADPS)} rad/s, zeta
     {_num(HOLD_DAMPING)}) at the start, held constant. Alpha command
     {_num(HOLD_ALPHA_DEG)} deg, stepped by {_num(HOLD_STEP_DEG)} deg
     at t = {_num(HOLD_STEP_T_S)} s. -->
<runscript name="GHAME alpha hold">
  <use aircraft="{MODEL_NAME}" initialize="alpha_hold_init"/>
  <run start="0" end="{_num(HOLD_END_S)}" dt="{_num(HOLD_DT_S)}">
    <!-- set when the script loads, so the initialisation frame (run_ic) already flies the
         autopilot: alpha command, elevator at the feedforward trim -->
    <property value="{_num(HOLD_THROTTLE)}"> ghame/throttle-cmd </property>
{sets}
    <event name="alpha step">
      <condition> simulation/sim-time-sec ge {_num(HOLD_STEP_T_S)} </condition>
      <set name="{AP}/alpha-target-rad" value="{alpha1!r}"/>
    </event>
  </run>
</runscript>
"""
    return init, script


def generate_planet_xml() -> str:
    """Return the text of ``planets/spherical_fixed.xml``: the point-mass model's Earth.

    A sphere of radius ``EARTH_RADIUS_M``, not rotating, with GM = g0 R^2 so that JSBSim's
    standard gravity GM / r^2 (``simulation/gravity-model`` = 0) is the guidance model's
    g0 (R / (R + h))^2. Lengths are written in feet with the exact 0.3048 (JSBSim's own M -> FT
    factor is 3.2808399, off by 1.5e-9).
    """
    radius_ft = EARTH_RADIUS_M * M_TO_FT
    gm_ft3ps2 = G0_MPS2 * EARTH_RADIUS_M**2 * M_TO_FT**3
    return f"""\
<?xml version="1.0"?>
<!-- GENERATED FILE - do not edit. Regenerate with: python -m aircraft.build_ghame
     The point-mass model's Earth (guidance/atmosphere.py): a sphere of radius
     {_num(EARTH_RADIUS_M)} m, not rotating, GM = g0 R^2 (g0 = {_num(G0_MPS2)} m/s2). Use with
     simulation/gravity-model = 0 (standard gravity GM / r^2). -->
<planet name="{SPHERICAL_PLANET}">
  <semimajor_axis unit="FT"> {_num(radius_ft)} </semimajor_axis>
  <semiminor_axis unit="FT"> {_num(radius_ft)} </semiminor_axis>
  <rotation_rate unit="RAD/SEC"> 0 </rotation_rate>
  <GM unit="FT3/SEC2"> {_num(gm_ft3ps2)} </GM>
  <J2> 0 </J2>
</planet>
"""


def generate_xml(
    aero_deck: Path = AERO_DECK, prop_deck: Path = PROP_DECK, polar_deck: Path = POLAR_DECK
) -> str:
    """Return the text of ``ghame.xml`` built from the GHAME6 decks (and the GHAME3 polar)."""
    aero = parse_deck(aero_deck)
    prop = parse_deck(prop_deck)
    polar = parse_deck(polar_deck)  # its free-text preamble is skipped by the parser
    sections = [
        _header(),
        _metrics(),
        _mass_balance(),
        _ground_reactions(),
        _external_reactions(),
        _propulsion(prop),
        f"""\
  <!-- The attitude autopilot (systems/{AUTOPILOT_FILE}.xml): its channels run before the flight
       control's in every frame and write fcs/*-cmd-deg while {AP}/engage = 1. -->
  <system file="systems/{AUTOPILOT_FILE}"/>
  <!-- The measurement channels and their lag (systems/{SENSORS_FILE}.xml; off by default). -->
  <system file="systems/{SENSORS_FILE}"/>
""",
        _flight_control(),
        _aerodynamics(aero, polar),
        "</fdm_config>\n",
    ]
    return "\n".join(sections)


def build(out_dir: Path | str = AIRCRAFT_DIR) -> Path:
    """Write the GHAME aircraft, its autopilot, its stock-JSBSim script and the planet.

    The files are ``<out_dir>/ghame/ghame.xml``, its ``systems/autopilot.xml``, the script
    ``scripts/alpha_hold.xml`` (with ``alpha_hold_init.xml``) and
    ``<out_dir>/planets/spherical_fixed.xml``.

    Parameters
    ----------
    out_dir : path-like
        JSBSim aircraft directory to write into (default: this ``aircraft/`` directory).

    Returns
    -------
    pathlib.Path
        The aircraft file written. Each write is atomic (temp file, then rename).
    """
    target = Path(out_dir) / MODEL_NAME / f"{MODEL_NAME}.xml"
    system = Path(out_dir) / MODEL_NAME / "systems" / f"{AUTOPILOT_FILE}.xml"
    planet = Path(out_dir) / PLANET_DIR.name / f"{SPHERICAL_PLANET}.xml"
    init, script = generate_alpha_hold_xml()
    scripts = Path(out_dir) / MODEL_NAME / "scripts" / "alpha_hold.xml"
    for path, text in (
        (target, generate_xml()),
        (system, generate_autopilot_xml()),
        (system.with_name(f"{SENSORS_FILE}.xml"), generate_sensors_xml()),
        (Path(out_dir) / MODEL_NAME / "alpha_hold_init.xml", init),
        (scripts, script),
        (planet, generate_planet_xml()),
    ):
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".xml.tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    return target


def main(argv: list[str] | None = None) -> int:
    """Command line entry point: ``python -m aircraft.build_ghame [--out-dir DIR]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", type=Path, default=AIRCRAFT_DIR, help="aircraft directory")
    args = parser.parse_args(argv)
    try:
        path = build(args.out_dir)
    except (OSError, DeckError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
