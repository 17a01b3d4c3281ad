"""Names of the guidance methods and constraint treatments, importable without the numerics.

The scenario schema validates these names; keeping them here means ``harness validate`` and the
reports do not import the estimator (filterpy) or the QP solver (qpsolvers).
"""

from __future__ import annotations

__all__ = ["METHODS", "TREATMENTS"]

#: Guidance methods, in the paper's order of comparison.
METHODS = ("open_loop", "tmpsp_classic", "mpsp", "proposed", "proposed_paper_penalty")
#: T-MPSP constraint treatments; ``"none"`` is the classic, unconstrained law.
TREATMENTS = ("none", "paper", "active_set", "qp")
