"""Exceptions raised by the guidance numerics.

The envelope errors subclass :class:`ValueError` and the solver error
:class:`FloatingPointError`, so that pure-numerics users can catch them without importing the
harness; the harness turns them into ``status: failed`` runs with the message as reason.
"""


class EnvelopeError(ValueError):
    """A model was evaluated outside the range its data covers (table, atmosphere)."""


class TableRangeError(EnvelopeError):
    """A table lookup fell outside the table's breakpoints."""


class AtmosphereRangeError(EnvelopeError):
    """Geometric altitude outside the supported range [-500 m, 86 km] (or NaN)."""


def atmosphere_range_error(h_m: float, h_min_m: float, h_max_m: float) -> AtmosphereRangeError:
    """The error of an altitude outside the US76 model range [h_min_m, h_max_m]."""
    return AtmosphereRangeError(
        f"geometric altitude {float(h_m)!r} m is outside the US76 model range "
        f"[{h_min_m:g}, {h_max_m:g}] m"
    )


class SolverError(FloatingPointError):
    """A solver returned a point outside its own constraints by more than its tolerance.

    A :class:`FloatingPointError` like the other numerical failures of a window solve, so the
    harness records the run as ``failed`` with the message as reason.
    """
