"""Exception hierarchy of the harness.

Every error a user can cause (a bad scenario file, a plant that cannot be built, results that
cannot be read) is a :class:`HarnessError`. The CLI turns these into one-line messages with exit
code 2 and no traceback. Any other exception is a bug and may show a traceback.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["HarnessError", "PlantError", "ResultsError", "ScenarioError"]


class HarnessError(Exception):
    """Base class of all errors the user can cause; the CLI prints them as one line."""


class ScenarioError(HarnessError):
    """An invalid scenario file, located by file, table and key.

    The message reads ``scenarios/x.toml: [guidance] horizon: expected an integer >= 2, got
    "seven"``. For a top-level key the table part is left out (``x.toml: seed: ...``); for an
    error about the whole file (syntax error, missing file) the key is left out too
    (``x.toml: invalid TOML: ...``).

    Parameters
    ----------
    path : str or pathlib.Path
        The scenario file, as the user gave it (usually relative).
    key : str or None
        The offending key. When `table` is not given, a dotted key is split at its last dot
        into table and key: ``"guidance.horizon"`` -> ``[guidance] horizon``,
        ``"reference.generator.h0_m"`` -> ``[reference.generator] h0_m``. None for an error
        about the whole file or a whole table.
    message : str
        What is wrong, e.g. ``expected a number > 0, got -1``.
    table : str or None, optional
        The table of `key`, dotted for nested tables (``"reference.generator"``). ``""`` means
        the top level (no splitting of `key`); None (default) means "split a dotted `key`".

    Attributes
    ----------
    path : str
        The file, as given.
    table : str
        The table, ``""`` for the top level.
    key : str or None
        The key within `table`.
    message : str
        What is wrong, without the location.
    """

    def __init__(
        self,
        path: str | Path,
        key: str | None,
        message: str,
        *,
        table: str | None = None,
    ) -> None:
        if table is None:
            table = ""
            if key is not None and "." in key:
                table, key = key.rsplit(".", 1)
        self.path = str(path)
        self.table = table
        self.key = key
        self.message = message
        super().__init__(self._format())

    def _format(self) -> str:
        if self.table and self.key is not None:
            location = f"[{self.table}] {self.key}"
        elif self.table:
            location = f"[{self.table}]"
        else:
            location = self.key
        if location is None:
            return f"{self.path}: {self.message}"
        return f"{self.path}: {location}: {self.message}"

    def __reduce__(self):  # keep the error picklable (multiprocessing campaigns)
        return (
            _rebuild_scenario_error,
            (self.path, self.key, self.message, self.table),
        )


def _rebuild_scenario_error(path: str, key: str | None, message: str, table: str) -> ScenarioError:
    return ScenarioError(path, key, message, table=table)


class PlantError(HarnessError):
    """A truth plant that cannot be built or cannot continue (e.g. missing aircraft data)."""


class ResultsError(HarnessError):
    """Results that cannot be written or read (missing or malformed ``summary.json``)."""


class MissingExtraError(HarnessError):
    """A method needs an optional dependency that is not installed (names the pip extra)."""
