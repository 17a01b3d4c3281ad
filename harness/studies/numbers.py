"""Numbers in a study's text output, printed with the digits that show which side they are on.

A value next to its bound (``q_max`` 150.05 kPa against 150 kPa) printed with the usual
four significant digits reads "150 kPa", on neither side. :func:`near_bound` prints a value
with the digits that show its distance from the bound (its last digit at most a tenth of that
distance, at least `digits`), so it reads on its own side; :func:`pair` does the same for two
values that must read apart (a margin's last passing and first failing value).
"""

from __future__ import annotations

import math

__all__ = ["MAX_DIGITS", "near_bound", "pair", "significant"]

#: Significant digits that print any double exactly (``repr`` round-trips with at most 17).
MAX_DIGITS = 17


def significant(x: float | None, digits: int = 6) -> str:
    """`x` to `digits` significant digits (``-`` for None, ``nan``/``inf`` as such)."""
    if x is None:
        return "-"
    return f"{float(x):.{digits}g}"


def _digits_apart(a: float, b: float, digits: int) -> int:
    """Significant digits for `a` next to `b`: their difference shows to two digits, in order.

    At least `digits`; enough that the last digit printed is at most a tenth of ``|a - b|``
    (150.05 against 150 prints 150.05, not 150.1), and that the two read in their order.
    """
    if not (math.isfinite(a) and math.isfinite(b)) or a == b:
        return digits
    start = digits
    if a != 0.0:
        last_place = math.floor(math.log10(abs(a - b))) - 1
        start = max(digits, math.floor(math.log10(abs(a))) - last_place + 1)
    for n in range(min(start, MAX_DIGITS), MAX_DIGITS + 1):
        ra, rb = float(f"{a:.{n}g}"), float(f"{b:.{n}g}")
        if (ra > rb) == (a > b) and ra != rb:
            return n
    return MAX_DIGITS


def near_bound(value: float | None, bound: float, unit: str = "", digits: int = 4) -> str:
    """A value printed so that it reads on its own side of `bound`.

    Parameters
    ----------
    value : float or None
        The value (None prints ``-``; NaN prints ``nan``).
    bound : float
        The bound it is compared with.
    unit : str
        Appended after a space when given (``"kPa"``).
    digits : int
        Least significant digits.

    Returns
    -------
    str
        E.g. ``near_bound(150.05, 150, "kPa")`` is ``"150.05 kPa"`` and
        ``near_bound(149.9999, 150)`` is ``"149.9999"``; a value equal to the bound prints
        as the bound does.
    """
    if value is None:
        text = "-"
    else:
        v = float(value)
        text = f"{v:.{_digits_apart(v, float(bound), digits)}g}"
    return f"{text} {unit}" if unit else text


def pair(a: float | None, b: float | None, digits: int = 6) -> tuple[str, str]:
    """Two values printed with the same digits, enough that they read apart and in order."""
    if a is None or b is None:
        return significant(a, digits), significant(b, digits)
    n = _digits_apart(float(a), float(b), digits)
    return f"{float(a):.{n}g}", f"{float(b):.{n}g}"
