"""GHAME vehicle constants, SI, in one place (``shared/vehicle/README.md``).

Imports nothing: the point-mass model (:mod:`guidance.vehicle`), the JSBSim aircraft builder
(``aircraft/build_ghame.py``), the JSBSim plant and its autopilot all read these.
"""

S_REF_M2 = 557.42
"""Reference (wing) area [m^2]."""
SPAN_M = 24.38
"""Reference span b [m]."""
CHORD_M = 22.86
"""Reference chord cbar [m]."""
CAPTURE_AREA_M2 = 27.87
"""Inlet capture area A_c of the thrust law [m^2]."""
GROSS_MASS_KG = 136_077.0
"""Take-off (full fuel) mass [kg]."""
FUEL_MASS_KG = 81_646.0
"""Fuel mass at full tank [kg]."""
EMPTY_MASS_KG = GROSS_MASS_KG - FUEL_MASS_KG
"""Burn-out mass [kg]."""
FUEL_AIR_RATIO = 0.029
"""Stoichiometric H2/air fuel-air ratio, the 0.029 of eq. (2)."""
G0_MPS2 = 9.80665
"""Standard gravitational acceleration [m/s^2] (exact, by definition)."""
EARTH_RADIUS_M = 6_371_000.0
"""Mean Earth radius of the point-mass model's spherical Earth [m]."""
THROTTLE_MAX = 2.0
"""Largest fuel equivalence ratio phi the engine accepts."""
INERTIA_FULL_KGM2 = (1.573e6, 31.6e6, 32.54e6, 0.38e6)
"""Ixx, Iyy, Izz, J13 at full fuel [kg m^2]. J13 is the tensor element (1, 3) as CADAC's GHAME6
uses it (``IBBB0`` in its ``propulsion.cpp``), so the product of inertia integral(x z dm), body
axes x forward z down, is -J13 (see ``aircraft/build_ghame.py``, "Product of inertia")."""
INERTIA_EMPTY_KGM2 = (1.18e6, 19.25e6, 20.2e6, 0.24e6)
"""Ixx, Iyy, Izz, J13 at burn-out [kg m^2] (CADAC's ``IBBB1``)."""
INERTIA_ARM_M = 5.0
"""Arm of the aircraft's inertia-scale point masses (mismatch catalogue) [m]."""
SURFACE_LIMIT_DEG = 20.0
"""Position limit of every control surface [deg]."""
