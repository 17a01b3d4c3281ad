"""CADAC deck parsing and linear table lookup for the GHAME data decks.

The decks are those of P. H. Zipfel's CADAC GHAME simulations (see
``harness/data/ghame/PROVENANCE.md``). CADAC holds the end value beyond a table's upper end;
here a lookup outside the breakpoints raises :class:`~guidance.errors.TableRangeError`
instead, so that leaving the data is always detected, never silently extrapolated.

Lookups are scalar and written with :mod:`bisect` rather than numpy because they sit in the
innermost loop of the EKF and T-MPSP (a few microseconds per call matters there).
"""

from __future__ import annotations

import re
from bisect import bisect_right
from dataclasses import dataclass

from guidance.errors import TableRangeError

# Relative slack at the table ends, so that a value equal to a breakpoint up to round-off
# (e.g. alpha = -3 deg converted through radians) is not reported as leaving the table.
_END_SLACK = 1e-9


def _locate(
    breakpoints: tuple[float, ...], x: float, table: str, variable: str
) -> tuple[int, float]:
    """Return the segment index ``i`` and fraction ``s`` with x = b[i] + s (b[i+1] - b[i])."""
    lo, hi = breakpoints[0], breakpoints[-1]
    slack = _END_SLACK * max(1.0, abs(lo), abs(hi))
    if not (lo - slack <= x <= hi + slack):  # also rejects NaN
        raise TableRangeError(
            f"table {table}: {variable} = {x:.6g} outside the data range [{lo:g}, {hi:g}]"
        )
    i = bisect_right(breakpoints, x) - 1
    i = min(max(i, 0), len(breakpoints) - 2)
    x0, x1 = breakpoints[i], breakpoints[i + 1]
    return i, (x - x0) / (x1 - x0)


@dataclass(frozen=True)
class Table1D:
    """Piecewise-linear table y(x).

    Parameters
    ----------
    name : str
        Deck name of the table, used in error messages.
    x : tuple of float
        Strictly increasing breakpoints.
    y : tuple of float
        Values at the breakpoints.
    variable : str
        Name of the independent variable, used in error messages.
    """

    name: str
    x: tuple[float, ...]
    y: tuple[float, ...]
    variable: str = "x"

    def __post_init__(self) -> None:
        if len(self.x) != len(self.y) or len(self.x) < 2:
            raise ValueError(f"table {self.name}: need >= 2 breakpoints and one value each")
        if any(b <= a for a, b in zip(self.x, self.x[1:], strict=False)):
            raise ValueError(f"table {self.name}: breakpoints must increase strictly")

    def __call__(self, x: float) -> float:
        """Interpolate y at ``x``; raise TableRangeError outside the breakpoints."""
        i, s = _locate(self.x, x, self.name, self.variable)
        y0 = self.y[i]
        return y0 + s * (self.y[i + 1] - y0)

    def value_slope(self, x: float) -> tuple[float, float]:
        """Return (y, dy/dx); the slope is that of the segment holding ``x``."""
        i, s = _locate(self.x, x, self.name, self.variable)
        y0, y1 = self.y[i], self.y[i + 1]
        return y0 + s * (y1 - y0), (y1 - y0) / (self.x[i + 1] - self.x[i])


@dataclass(frozen=True)
class Table2D:
    """Bilinear table z(x1, x2) with ``z[i][j]`` at (x1[i], x2[j]).

    Parameters
    ----------
    name : str
        Deck name of the table.
    x1, x2 : tuple of float
        Strictly increasing breakpoints of the row and column variables.
    z : tuple of tuple of float
        Values, ``len(x1)`` rows of ``len(x2)`` values.
    variables : tuple of str
        Names of (x1, x2), used in error messages.
    """

    name: str
    x1: tuple[float, ...]
    x2: tuple[float, ...]
    z: tuple[tuple[float, ...], ...]
    variables: tuple[str, str] = ("x1", "x2")

    def __post_init__(self) -> None:
        if len(self.z) != len(self.x1) or any(len(row) != len(self.x2) for row in self.z):
            raise ValueError(f"table {self.name}: values must be {len(self.x1)}x{len(self.x2)}")
        for bp in (self.x1, self.x2):
            if len(bp) < 2 or any(b <= a for a, b in zip(bp, bp[1:], strict=False)):
                raise ValueError(f"table {self.name}: breakpoints must increase strictly")

    def __call__(self, x1: float, x2: float) -> float:
        """Interpolate z at (x1, x2)."""
        return self.value_gradient(x1, x2)[0]

    def value_gradient(self, x1: float, x2: float) -> tuple[float, float, float]:
        """Return (z, dz/dx1, dz/dx2) of the bilinear patch holding (x1, x2)."""
        i, s = _locate(self.x1, x1, self.name, self.variables[0])
        j, t = _locate(self.x2, x2, self.name, self.variables[1])
        z00 = self.z[i][j]
        z01 = self.z[i][j + 1]
        z10 = self.z[i + 1][j]
        z11 = self.z[i + 1][j + 1]
        za = z00 + t * (z01 - z00)
        zb = z10 + t * (z11 - z10)
        dz_dt = (1.0 - s) * (z01 - z00) + s * (z11 - z10)
        return (
            za + s * (zb - za),
            (zb - za) / (self.x1[i + 1] - self.x1[i]),
            dz_dt / (self.x2[j + 1] - self.x2[j]),
        )


_HEADER = re.compile(r"^\s*([12])DIM\s+(\S+)")
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def parse_deck(text: str) -> dict[str, Table1D | Table2D]:
    """Parse a CADAC ``.asc`` deck into tables keyed by deck name.

    Parameters
    ----------
    text : str
        Deck contents. ``1DIM name`` / ``NX1 n`` is followed by n lines ``x value``;
        ``2DIM name`` / ``NX1 n1 NX2 n2`` by max(n1, n2) lines, the k-th holding the k-th
        first-variable breakpoint (k < n1), the k-th second-variable breakpoint and, for
        k < n1, the n2 values of row k. Text after ``//`` is a comment.

    Returns
    -------
    dict
        ``{name: Table1D | Table2D}``.
    """
    lines = [ln.split("//")[0] for ln in text.splitlines()]
    tables: dict[str, Table1D | Table2D] = {}
    k = 0
    while k < len(lines):
        m = _HEADER.match(lines[k])
        if not m:
            k += 1
            continue
        ndim, name = int(m.group(1)), m.group(2)
        sizes = [int(v) for v in re.findall(r"NX\d\s+(\d+)", lines[k + 1])]
        k += 2
        if ndim == 1:
            (n,) = sizes
            rows = [[float(v) for v in _NUMBER.findall(lines[k + r])] for r in range(n)]
            tables[name] = Table1D(name, tuple(r[0] for r in rows), tuple(r[1] for r in rows))
            k += n
        else:
            n1, n2 = sizes
            x1: list[float] = []
            x2: list[float] = []
            z: list[tuple[float, ...]] = []
            for r in range(max(n1, n2)):
                nums = [float(v) for v in _NUMBER.findall(lines[k + r])]
                if r < n1:
                    x1.append(nums[0])
                    x2.append(nums[1])
                    z.append(tuple(nums[2 : 2 + n2]))
                else:
                    x2.append(nums[0])
            tables[name] = Table2D(name, tuple(x1), tuple(x2), tuple(z))
            k += max(n1, n2)
    return tables
