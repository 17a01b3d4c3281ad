"""Exact imperial <-> SI factors for the JSBSim boundary (JSBSim works in ft, slug, lbf, Rankine).

The harness is SI inside; JSBSim properties are imperial. Every conversion the JSBSim adapter
makes goes through one of these factors, defined from the exact international definitions
(1 ft = 0.3048 m, 1 lb = 0.45359237 kg, g0 = 9.80665 m/s^2), so that each is exercised by
``tests/unit/test_units.py``. Multiply an imperial value by ``X_TO_SI`` to get SI; divide an SI
value by it to get imperial.
"""

from __future__ import annotations

import math

from guidance.ghame_constants import G0_MPS2

__all__ = [
    "DEG_TO_RAD",
    "FT_TO_M",
    "FT2_TO_M2",
    "FTPS_TO_MPS",
    "IN_TO_M",
    "LBF_TO_N",
    "LBM_TO_KG",
    "LBSFT_TO_NM",
    "PSF_TO_PA",
    "RANKINE_TO_K",
    "SLUG_TO_KG",
    "SLUGFT2_TO_KGM2",
    "SLUGFT3_TO_KGM3",
]

FT_TO_M = 0.3048
IN_TO_M = FT_TO_M / 12.0
FT2_TO_M2 = FT_TO_M**2
FTPS_TO_MPS = FT_TO_M
LBM_TO_KG = 0.45359237
LBF_TO_N = LBM_TO_KG * G0_MPS2
SLUG_TO_KG = LBF_TO_N / FT_TO_M  # 1 slug = 1 lbf s^2 / ft
SLUGFT2_TO_KGM2 = SLUG_TO_KG * FT2_TO_M2
SLUGFT3_TO_KGM3 = SLUG_TO_KG / FT_TO_M**3
PSF_TO_PA = LBF_TO_N / FT2_TO_M2
LBSFT_TO_NM = LBF_TO_N * FT_TO_M
RANKINE_TO_K = 5.0 / 9.0
DEG_TO_RAD = math.pi / 180.0
