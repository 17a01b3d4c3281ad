"""Dispersions of a campaign: per-parameter distributions and the samplers that draw cases.

A dispersion names one scalar scenario key by its dotted file path (``deviations.drho``,
``initial.dh_m``, ``sensors.h_std_m``) and a marginal distribution, in file units:

- ``uniform``: ``low``, ``high`` (the ranges of (52));
- ``normal``: ``mean``, ``std``;
- ``truncnorm``: ``mean``, ``std``, ``low``, ``high`` (a normal cut to [low, high]);
- ``lognormal``: ``mean``, ``std`` *of the variable* (not of its log), ``mean > 0``: the log
  is normal with ``sigma_log^2 = log(1 + (std/mean)^2)``, ``mu_log = log(mean) - sigma_log^2/2``.

The samplers draw points of the unit hypercube [0, 1)^d, one coordinate per dispersion, which
each marginal's inverse CDF (``ppf``) maps to values: ``lhs`` (Latin hypercube,
:func:`latin_hypercube`, the numbers of ``scipy.stats.qmc.LatinHypercube``), ``sobol``
(scrambled Sobol', ``scipy.stats.qmc.Sobol``; best with a power-of-two number of samples),
``random`` (``numpy.random.Generator.random``).
``corners`` is not random: every 2^d combination of the range ends plus the centre. The range
ends are ``low``/``high`` for ``uniform`` and ``truncnorm``, ``mean -/+ 3 std`` for ``normal``,
the quantiles of the normal's -/+ 3 std (probabilities Phi(-/+3)) for ``lognormal``; the centre
is the midpoint of the ends.

This module does no I/O and imports nothing from the scenario loader, which builds
:class:`Dispersion` objects with :func:`parse_dispersion`.
"""

from __future__ import annotations

import difflib
import itertools
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "DISTRIBUTIONS",
    "MAX_CASES",
    "WARN_CASES",
    "SAMPLERS",
    "Dispersion",
    "case_seed",
    "draw",
    "parse_dispersion",
]

#: Distributions and their required parameters, in the order they are written back.
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "truncnorm": ("mean", "std", "low", "high"),
    "lognormal": ("mean", "std"),
}
#: Samplers of the case table.
SAMPLERS: tuple[str, ...] = ("lhs", "sobol", "random", "corners")
#: Largest case table a campaign accepts (``[campaign] samples``, ``--samples``, 2^n + 1 corners):
#: 100 000 cases of a few seconds each is days on a cluster; more is a typo, and the case table
#: alone would take gigabytes.
MAX_CASES = 100_000
#: Above this many cases a campaign warns (hours of compute on one machine).
WARN_CASES = 10_000
#: Half-width of a normal's "range" for ``corners``, in standard deviations.
NORMAL_CORNER_STDS = 3.0


@dataclass(frozen=True)
class Dispersion:
    """One dispersed scenario key and its marginal distribution (file units).

    Attributes
    ----------
    key : str
        Dotted scenario path of the key, e.g. ``"deviations.drho"``.
    dist : str
        ``"uniform"``, ``"normal"``, ``"truncnorm"`` or ``"lognormal"``.
    low, high : float or None
        Range (``uniform``, ``truncnorm``).
    mean, std : float or None
        Location and scale (``normal``, ``truncnorm``; ``lognormal``: of the variable).
    """

    key: str
    dist: str
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = None

    def ends(self) -> tuple[float, float]:
        """The two range ends used by ``corners`` (normal: mean -/+ 3 std)."""
        if self.dist == "normal":
            return (
                self.mean - NORMAL_CORNER_STDS * self.std,
                self.mean + NORMAL_CORNER_STDS * self.std,
            )
        if self.dist == "lognormal":
            mu, s = self.log_parameters()
            return (math.exp(mu - NORMAL_CORNER_STDS * s), math.exp(mu + NORMAL_CORNER_STDS * s))
        return self.low, self.high

    def log_parameters(self) -> tuple[float, float]:
        """A ``lognormal``'s (mu_log, sigma_log): mean and std of the log of the variable."""
        s2 = math.log1p((self.std / self.mean) ** 2)
        return math.log(self.mean) - 0.5 * s2, math.sqrt(s2)

    def centre(self) -> float:
        """The midpoint of :meth:`ends` (the centre case of ``corners``)."""
        lo, hi = self.ends()
        return 0.5 * (lo + hi)

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Map unit-interval points through the inverse CDF of the marginal.

        Parameters
        ----------
        u : numpy.ndarray
            Shape (n,), values in [0, 1).

        Returns
        -------
        numpy.ndarray
            Shape (n,), the drawn values in file units.
        """
        u = np.asarray(u, dtype=float)
        if self.dist == "uniform":
            return self.low + u * (self.high - self.low)
        from scipy import stats

        if self.dist == "normal":
            return stats.norm.ppf(u, loc=self.mean, scale=self.std)
        if self.dist == "lognormal":
            mu, s = self.log_parameters()
            return stats.lognorm.ppf(u, s, scale=math.exp(mu))
        a = (self.low - self.mean) / self.std
        b = (self.high - self.mean) / self.std
        return stats.truncnorm.ppf(u, a, b, loc=self.mean, scale=self.std)

    def to_file(self) -> dict[str, Any]:
        """The inline table as a user writes it: ``{dist = ..., <parameters>}``."""
        out: dict[str, Any] = {"dist": self.dist}
        for name in DISTRIBUTIONS[self.dist]:
            out[name] = getattr(self, name)
        return out


def _show(value: Any) -> str:
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def parse_dispersion(key: str, table: Any) -> Dispersion:
    """Validate one distribution table ``{dist = ..., ...}`` of ``[campaign.dispersions]``.

    Parameters
    ----------
    key : str
        Dotted scenario path it disperses (not checked here).
    table : object
        The parsed TOML value.

    Returns
    -------
    Dispersion

    Raises
    ------
    ValueError
        With a message for the user (no location): unknown ``dist``, a missing, unknown or
        non-finite parameter, ``std <= 0``, ``low >= high``, a lognormal ``mean <= 0``.
    """
    if not isinstance(table, Mapping):
        raise ValueError(
            f'expected a distribution table such as {{ dist = "uniform", low = -0.1, '
            f"high = 0.1 }}, got {_show(table)}"
        )
    dist = table.get("dist")
    if dist is None:
        raise ValueError(f"missing dist (one of {', '.join(DISTRIBUTIONS)})")
    if not isinstance(dist, str) or dist not in DISTRIBUTIONS:
        close = difflib.get_close_matches(str(dist), list(DISTRIBUTIONS), n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise ValueError(
            f"dist: expected one of {', '.join(DISTRIBUTIONS)}, got {_show(dist)}{hint}"
        )
    needed = DISTRIBUTIONS[dist]
    for name in table:
        if name != "dist" and name not in needed:
            close = difflib.get_close_matches(name, list(needed), n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise ValueError(
                f"unknown parameter '{name}' of a {dist} distribution "
                f"(it takes {', '.join(needed)}){hint}"
            )
    values: dict[str, float] = {}
    for name in needed:
        if name not in table:
            raise ValueError(f"missing parameter '{name}' of a {dist} distribution")
        v = table[name]
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ValueError(f"{name}: expected a finite number, got {_show(v)}")
        values[name] = float(v)
    if "std" in values and values["std"] <= 0.0:
        raise ValueError(f"std: expected a number > 0, got {_show(table['std'])}")
    if dist == "lognormal" and values["mean"] <= 0.0:
        raise ValueError(f"mean: a lognormal's mean must be > 0, got {_show(table['mean'])}")
    if "low" in values and not values["low"] < values["high"]:
        raise ValueError(
            f"low must be < high, got low = {_show(table['low'])}, high = {_show(table['high'])}"
        )
    return Dispersion(key=key, dist=dist, **values)


def case_seed(root_seed: int, case_id: int) -> int:
    """The seed of one case, from the campaign's root seed and the case id.

    ``SeedSequence([root_seed, case_id])``: independent of the order or the process in which
    cases run, so no executor or worker count can change a case.
    """
    return int(np.random.SeedSequence([root_seed, case_id]).generate_state(1)[0])


def latin_hypercube(n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    """`n` points of a random Latin hypercube in [0, 1)^d: each column one point per stratum.

    Point i of column j is ``(p_ij - U_ij) / n`` with ``p_.j`` a random permutation of 1..n
    and ``U`` uniform on [0, 1): the numbers of ``scipy.stats.qmc.LatinHypercube(d,
    rng=rng).random(n)`` (scipy >= 1.15: its default strength 1, scrambled, not optimised,
    drawn from a child of `rng`'s seed sequence), pinned here so that a case table does not
    change with scipy's version, and so that drawing one does not import ``scipy.stats``
    (about a second of a small campaign's start). `tests/unit/test_dispersions.py` checks the
    two agree.
    """
    bits = rng.bit_generator
    child = np.random.Generator(type(bits)(bits.seed_seq.spawn(1)[0]))
    jitter = child.uniform(size=(n, d))
    strata = np.tile(np.arange(1, n + 1), (d, 1))
    for column in strata:
        child.shuffle(column)
    return (strata.T - jitter) / n


def _unit_points(sampler: str, n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    if d == 0:
        return np.zeros((n, 0))
    if sampler == "lhs":
        return latin_hypercube(n, d, rng)
    if sampler == "sobol":
        from scipy.stats import qmc

        with warnings.catch_warnings():  # "balance properties" for n not a power of two
            warnings.simplefilter("ignore", UserWarning)
            return qmc.Sobol(d, scramble=True, rng=rng).random(n)
    if sampler == "random":
        return rng.random((n, d))
    raise ValueError(f"unknown sampler {sampler!r}")


def draw(
    dispersions: Sequence[Dispersion], sampler: str, samples: int, rng: np.random.Generator
) -> np.ndarray:
    """Draw the values of every case.

    Parameters
    ----------
    dispersions : sequence of Dispersion
        The d dispersed keys, in column order.
    sampler : str
        One of :data:`SAMPLERS`.
    samples : int
        Number of cases (ignored by ``corners``, which gives 2^d + 1).
    rng : numpy.random.Generator
        Source of the sampler's randomness (unused by ``corners``).

    Returns
    -------
    numpy.ndarray
        Shape (n_cases, d), file units; row i is case i.
    """
    d = len(dispersions)
    if sampler == "corners":
        ends = [disp.ends() for disp in dispersions]
        rows = [list(combo) for combo in itertools.product(*ends)] if d else []
        rows.append([disp.centre() for disp in dispersions])
        return np.array(rows, dtype=float).reshape(len(rows), d)
    u = _unit_points(sampler, samples, d, rng)
    out = np.empty((samples, d))
    for j, disp in enumerate(dispersions):
        out[:, j] = disp.ppf(u[:, j])
    return out
