"""CADAC deck parsing and linear table lookup for the GHAME data decks.

The decks are those of P. H. Zipfel's CADAC GHAME simulations (see
``aircraft/decks/PROVENANCE.md``). CADAC holds the end value beyond a table's upper end;
here a lookup outside the breakpoints raises :class:`~guidance.errors.TableRangeError`
instead, so that leaving the data is always detected, never silently extrapolated.

Lookups are scalar and written with :mod:`bisect` rather than numpy because they sit in the
innermost loop of the EKF and T-MPSP (a few microseconds per call matters there).
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass

from guidance.errors import TableRangeError

# Relative slack at the table ends, so that a value equal to a breakpoint up to round-off
# (e.g. alpha = -3 deg converted through radians) is not reported as leaving the table.
_END_SLACK = 1e-9


def locate(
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
    comment : str
        The deck's comment on the table's size line.
    """

    name: str
    x: tuple[float, ...]
    y: tuple[float, ...]
    variable: str = "x"
    comment: str = ""

    def __post_init__(self) -> None:
        if len(self.x) != len(self.y) or len(self.x) < 2:
            raise ValueError(f"table {self.name}: need >= 2 breakpoints and one value each")
        if any(b <= a for a, b in zip(self.x, self.x[1:], strict=False)):
            raise ValueError(f"table {self.name}: breakpoints must increase strictly")

    def __call__(self, x: float) -> float:
        """Interpolate y at ``x``; raise TableRangeError outside the breakpoints."""
        i, s = locate(self.x, x, self.name, self.variable)
        y0 = self.y[i]
        return y0 + s * (self.y[i + 1] - y0)

    def value_slope(self, x: float) -> tuple[float, float]:
        """Return (y, dy/dx); the slope is that of the segment holding ``x``."""
        i, s = locate(self.x, x, self.name, self.variable)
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
    comment : str
        The deck's comment on the table's size line.
    """

    name: str
    x1: tuple[float, ...]
    x2: tuple[float, ...]
    z: tuple[tuple[float, ...], ...]
    variables: tuple[str, str] = ("x1", "x2")
    comment: str = ""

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
        i, s = locate(self.x1, x1, self.name, self.variables[0])
        j, t = locate(self.x2, x2, self.name, self.variables[1])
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


class DeckError(ValueError):
    """A deck does not follow the CADAC deck format."""


def _strip_comment(line: str) -> tuple[str, str]:
    body, sep, comment = line.partition("//")
    return body.strip(), comment.strip() if sep else ""


def _parse_size(tokens: list[str], keys: tuple[str, ...], where: str) -> list[int]:
    if len(tokens) != 2 * len(keys) or tuple(tokens[0::2]) != keys:
        raise DeckError(f"{where}: expected '{' n '.join(keys)} n', got {' '.join(tokens)!r}")
    try:
        sizes = [int(t) for t in tokens[1::2]]
    except ValueError:
        raise DeckError(
            f"{where}: table sizes must be integers, got {' '.join(tokens)!r}"
        ) from None
    if min(sizes) < 1:
        raise DeckError(f"{where}: table sizes must be >= 1, got {sizes}")
    return sizes


def parse_deck(text: str, source: str = "<deck>") -> dict[str, Table1D | Table2D]:
    """Parse a CADAC ``.asc`` deck into its tables, in file order.

    Parameters
    ----------
    text : str
        Deck contents. Free text (title, references) may precede the first table. Then
        ``1DIM name`` / ``NX1 n`` is followed by n lines ``x value``; ``2DIM name`` /
        ``NX1 n1 NX2 n2`` by max(n1, n2) lines, the k-th holding the k-th first-variable
        breakpoint (k < n1), the k-th second-variable breakpoint (k < n2) and, for k < n1, the
        n2 values of row k. Text after ``//`` is a comment; the size line's comment is kept.
    source : str
        Name used in error messages.

    Returns
    -------
    dict
        ``{name: Table1D | Table2D}``.

    Raises
    ------
    DeckError
        On any deviation from the format after the preamble (token counts, non-numbers,
        breakpoints that do not increase, duplicate names).
    """
    lines = [(i + 1, *_strip_comment(raw)) for i, raw in enumerate(text.splitlines())]
    pos = next(
        (i for i, (_, body, _) in enumerate(lines) if body.split()[:1] in (["1DIM"], ["2DIM"])),
        len(lines),
    )
    tables: dict[str, Table1D | Table2D] = {}

    def next_line() -> tuple[int, str, str]:
        nonlocal pos
        while pos < len(lines):
            lineno, body, comment = lines[pos]
            pos += 1
            if body:
                return lineno, body, comment
        raise DeckError(f"{source}: unexpected end of file")

    while any(body for _, body, _ in lines[pos:]):
        lineno, body, _ = next_line()
        tokens = body.split()
        where = f"{source}:{lineno}"
        if tokens[0] not in ("1DIM", "2DIM") or len(tokens) != 2:
            raise DeckError(f"{where}: expected '1DIM name' or '2DIM name', got {body!r}")
        kind, name = tokens
        if name in tables:
            raise DeckError(f"{where}: duplicate table {name!r}")
        size_lineno, size_body, comment = next_line()
        size_where = f"{source}:{size_lineno}"
        if kind == "1DIM":
            (n1,) = _parse_size(size_body.split(), ("NX1",), size_where)
            n2 = 0
        else:
            n1, n2 = _parse_size(size_body.split(), ("NX1", "NX2"), size_where)
        x1: list[float] = []
        x2: list[float] = []
        rows: list[tuple[float, ...]] = []
        for k in range(n1 if kind == "1DIM" else max(n1, n2)):
            row_lineno, row_body, _ = next_line()
            row_where = f"{source}:{row_lineno}"
            try:
                numbers = [float(t) for t in row_body.split()]
            except ValueError:
                raise DeckError(f"{row_where}: non-numeric entry in {row_body!r}") from None
            expected = 2 if kind == "1DIM" else (k < n1) + (k < n2) + (n2 if k < n1 else 0)
            if len(numbers) != expected:
                raise DeckError(
                    f"{row_where}: table {name}: expected {expected} numbers on line {k + 1},"
                    f" got {len(numbers)}"
                )
            if kind == "1DIM":
                x1.append(numbers[0])
                rows.append((numbers[1],))
                continue
            if k < n1:
                x1.append(numbers.pop(0))
            if k < n2:
                x2.append(numbers.pop(0))
            if k < n1:
                rows.append(tuple(numbers))
        for label, axis in (("first", x1), ("second", x2)):
            if any(b <= a for a, b in zip(axis, axis[1:], strict=False)):
                raise DeckError(f"{where}: table {name}: {label} breakpoints not increasing")
        if kind == "1DIM":
            tables[name] = Table1D(name, tuple(x1), tuple(r[0] for r in rows), comment=comment)
        else:
            tables[name] = Table2D(name, tuple(x1), tuple(x2), tuple(rows), comment=comment)
    return tables
