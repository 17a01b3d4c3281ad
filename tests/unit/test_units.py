"""The imperial <-> SI factors of guidance.units against their published values.

NIST SP 811 (2008), appendix B; exact where the definition is exact (1 ft = 0.3048 m,
1 lb = 0.45359237 kg, g0 = 9.80665 m/s^2). The same factors against JSBSim:
tests/integration/test_jsbsim_units.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from guidance import units


@pytest.mark.parametrize(
    ("factor", "published", "rtol"),
    [
        ("FT_TO_M", 0.3048, 0.0),
        ("IN_TO_M", 0.0254, 1e-15),
        ("FT2_TO_M2", 0.09290304, 1e-15),
        ("FTPS_TO_MPS", 0.3048, 0.0),
        ("LBM_TO_KG", 0.45359237, 0.0),
        ("LBF_TO_N", 4.4482216152605, 1e-14),
        ("SLUG_TO_KG", 14.593902937206, 1e-12),
        ("SLUGFT2_TO_KGM2", 1.3558179483314, 1e-12),
        ("SLUGFT3_TO_KGM3", 515.3788183932, 1e-12),
        ("PSF_TO_PA", 47.88025898034, 1e-12),
        ("LBSFT_TO_NM", 1.3558179483314, 1e-12),
        ("RANKINE_TO_K", 5.0 / 9.0, 0.0),
        ("DEG_TO_RAD", 0.017453292519943295, 1e-16),
    ],
)
def test_factor_matches_the_published_value(factor, published, rtol):
    got = getattr(units, factor)
    np.testing.assert_allclose(got, published, rtol=rtol, err_msg=f"{factor}: expected vs got")
