"""The yardsticks a report judges its statistics against: chi-square bands of averaged NEES.

A NEES of an ``n``-state estimate is chi-square with ``n`` degrees of freedom when the filter
is consistent. Its average over ``N`` independent samples (``N`` guidance steps of one flight,
or the flights of ``R`` runs) is chi-square with ``n N`` degrees of freedom divided by ``N``
(Bar-Shalom, Li & Kirubarajan 2001, section 5.4), so the band narrows as ``N`` grows: the
one-step band [0.48, 11.14] of four states becomes about [3.75, 4.26] for a mean over 250 steps.
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy.stats import chi2

__all__ = ["NeesBand", "nees_band"]


@dataclass(frozen=True)
class NeesBand:
    """The two-sided band of an averaged NEES and what it averages.

    Attributes
    ----------
    low, high : float
        The band, in NEES units (already divided by `n_avg`).
    dof : int
        Degrees of freedom of one NEES sample (the number of estimated states).
    n_avg : int
        How many samples the mean is over (1: one step).
    over : str
        What they are: ``"step"``, ``"steps"`` (one flight) or ``"runs"``.
    confidence : float
        The band's probability (0.95: 2.5 % in each tail).
    """

    low: float
    high: float
    dof: int
    n_avg: int
    over: str
    confidence: float

    def contains(self, value: float) -> bool:
        """Whether `value` lies in the band (a NaN never does)."""
        return bool(self.low <= value <= self.high)

    def judge(self, value: float) -> str:
        """``consistent``, ``conservative`` (below: the filter's σ too large) or ``optimistic``."""
        if self.contains(value):
            return "consistent"
        return "conservative" if value < self.low else "optimistic"

    @property
    def what(self) -> str:
        """What the mean is over, in words: "one step", "a mean over 250 steps"."""
        if self.n_avg == 1:
            return "one step"
        return f"a mean over {self.n_avg} {self.over}"

    @property
    def formula(self) -> str:
        """The band's formula, with its numbers, for a caption."""
        a = (1 - self.confidence) / 2
        n, k = self.dof, self.n_avg
        if k == 1:
            return (
                f"[χ²_{n}({a:g}), χ²_{n}({1 - a:g})] = [{self.low:.2f}, {self.high:.2f}] "
                f"({n} states, one step)"
            )
        return (
            f"[χ²_{n * k}({a:g}), χ²_{n * k}({1 - a:g})] / {k} = [{self.low:.2f}, {self.high:.2f}] "
            f"({n} states, {self.what})"
        )


def nees_band(dof: int, n_avg: int = 1, confidence: float = 0.95, over: str = "steps") -> NeesBand:
    """The `confidence` band of a NEES averaged over `n_avg` samples of `dof` states.

    Parameters
    ----------
    dof : int
        States of one NEES sample (4: the deviations of (7)).
    n_avg : int
        Samples averaged (1: one step; ``K`` steps of a flight; ``R`` runs).
    confidence : float
        Probability inside the band, split evenly between the tails.
    over : str
        What the samples are (``"steps"`` or ``"runs"``), for the band's text.

    Returns
    -------
    NeesBand
        ``chi2.ppf((1 ± confidence)/2, dof * n_avg) / n_avg``.
    """
    n_avg = max(int(n_avg), 1)
    a = (1 - confidence) / 2
    lo, hi = chi2.ppf([a, 1 - a], dof * n_avg) / n_avg
    return NeesBand(
        float(lo), float(hi), int(dof), n_avg, "step" if n_avg == 1 else over, confidence
    )
