"""Physical-failure reasons shared by the truth plants (:class:`~harness.errors.PlantFailure`)."""

from __future__ import annotations


def ground_impact(t_s: float, dt_s: float, h_prev_m: float, h_m: float) -> str:
    """The ground-impact reason, at the time h crossed 0, linear over the last step.

    Parameters
    ----------
    t_s : float
        Time of the sample ``h_m`` (the first at or below the ground) [s].
    dt_s : float
        Step between the two samples [s].
    h_prev_m, h_m : float
        Altitude one step before and at ``t_s`` [m]; when ``h_prev_m`` is not above the
        ground too, the impact is put at ``t_s``.

    Returns
    -------
    str
        ``"ground impact at t = 12.34 s"``.
    """
    t_impact = t_s
    if h_prev_m > 0.0 >= h_m:
        t_impact = t_s - dt_s * (-h_m) / (h_prev_m - h_m)
    return f"ground impact at t = {t_impact:.2f} s"
