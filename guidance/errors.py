"""Exceptions raised by the guidance numerics.

The envelope errors subclass :class:`ValueError` and the solver error
:class:`FloatingPointError`, so that pure-numerics users can catch them without importing the
harness; the harness turns them into ``status: failed`` runs with the message as reason.
"""


class EnvelopeError(ValueError):
    """A model was evaluated outside the range its data covers (table, atmosphere)."""


class TableRangeError(EnvelopeError):
    """A table lookup fell outside the table's breakpoints."""


class SolverError(FloatingPointError):
    """A solver returned a point outside its own constraints by more than its tolerance.

    A :class:`FloatingPointError` like the other numerical failures of a window solve, so the
    harness records the run as ``failed`` with the message as reason.
    """
