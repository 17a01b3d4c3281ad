"""Exceptions raised by the guidance numerics.

They subclass :class:`ValueError` so that pure-numerics users can catch them without importing
the harness; the harness turns them into ``status: failed`` runs with the message as reason.
"""


class EnvelopeError(ValueError):
    """A model was evaluated outside the range its data covers (table, atmosphere)."""


class TableRangeError(EnvelopeError):
    """A table lookup fell outside the table's breakpoints."""
