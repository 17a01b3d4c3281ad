"""Status codes of the kernels, and the exceptions their wrappers raise from them."""

from __future__ import annotations

from guidance.errors import TableRangeError, atmosphere_range_error

OK = 0
ATMOSPHERE = 1  # geometric altitude outside the US76 range (value: h_m)
MACH = 2  # Mach outside the shared Mach breakpoints (value: Mach)
ALPHA = 3  # alpha_deg outside the capture-area table (value: alpha_deg)
THROTTLE = 4  # throttle outside the specific-impulse table (value: throttle)
NOT_FINITE = 5  # the plant state is not finite (value: unused)
GROUND = 6  # the plant reached h <= 0 (value: the altitude one step before)
BOX_ALPHA = 7  # the QP (43) returned an alpha outside the box beyond its tolerance (value: it)
BOX_THROTTLE = 8  # the same for a throttle (value: the throttle)

#: Geometric-altitude range of the US76 model (m), reported by ATMOSPHERE.
H_MIN_M = -500.0
H_MAX_M = 86_000.0


def raise_status(status: int, value: float, model=None) -> None:
    """Raise the exception the pure-Python code raised for ``status`` (no-op for OK).

    Parameters
    ----------
    status : int
        A kernel's status code.
    value : float
        The offending value the kernel returned with it.
    model : GhameModel, optional
        Needed for the table codes (table names and ranges).
    """
    if status == OK:
        return
    if status == ATMOSPHERE:
        raise atmosphere_range_error(value, H_MIN_M, H_MAX_M)
    if status in (MACH, ALPHA, THROTTLE):
        if status == MACH:
            table, variable, bp = "GHAME3 (Mach tables)", "Mach", model.cd0.x
        elif status == ALPHA:
            table, variable, bp = model.ca.name, "alpha_deg", model.ca.x1
        else:
            table, variable, bp = model.spi.name, "throttle", model.spi.x1
        raise TableRangeError(
            f"table {table}: {variable} = {value:.6g} outside the data range "
            f"[{bp[0]:g}, {bp[-1]:g}]"
        )
    if status in (BOX_ALPHA, BOX_THROTTLE):
        from guidance.core.qp import BOX_TOL
        from guidance.errors import SolverError

        variable = "alpha_rad" if status == BOX_ALPHA else "throttle"
        raise SolverError(
            f"T-MPSP window QP (43) returned {variable} = {value:.6g}, outside the control box "
            f"by more than the solver tolerance {BOX_TOL:.3g}"
        )
    raise FloatingPointError(f"kernel status {status}")
