"""Names of the guidance methods and constraint treatments, importable without the numerics.

The scenario schema validates these names; keeping them here means ``harness validate`` and the
reports do not import the estimator (filterpy) or the QP solver (daqp).
"""

from __future__ import annotations

__all__ = ["DEFAULT_METHODS", "METHODS", "TREATMENTS"]

#: Guidance methods, in the paper's order of comparison.
METHODS = (
    "open_loop",
    "tmpsp_classic",
    "mpsp",
    "proposed",
    "proposed_paper_penalty",
    "proposed_q",
    "nmpc",
)
#: What a scenario runs when it names no methods: all but nmpc, the optimality and speed
#: reference, which needs the optional CasADi extra and is an order of magnitude slower.
DEFAULT_METHODS = tuple(m for m in METHODS if m != "nmpc")
#: T-MPSP constraint treatments; ``"none"`` is the classic, unconstrained law.
TREATMENTS = ("none", "paper", "active_set", "qp")
