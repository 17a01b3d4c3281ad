"""Read a results directory (a run or a campaign) into what the report needs.

A run directory holds ``summary.json`` (kind ``"run"``) and one ``<method>.csv`` time history
per method; a campaign directory holds ``summary.json`` (kind ``"campaign"``), the per-case
results table ``results.csv`` (one row per (case_id, method), flattened field names such as
``terminal.dh_m``) and the case table with the drawn values. Anything missing or malformed is a
:class:`~harness.errors.ResultsError` naming the file.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from harness.errors import ResultsError
from harness.results.contract import REQUIRED_RUN_FIELDS, RESULTS, SUMMARY, read_summary
from harness.results.gate import judged_columns, replaced_ids, row_judgement

__all__ = ["CampaignResults", "RunResults", "load_results", "select_methods"]

#: The campaign's case table.
CASE_TABLE = "cases.csv"
#: The campaign's per-(case, method) results table.
CAMPAIGN_RESULTS = RESULTS
#: The campaign's saved histories (``--save-histories``): ``case_000017_proposed.csv``.
HISTORIES = "histories"
_RUN_FIELDS = REQUIRED_RUN_FIELDS


def _read_csv(path: Path) -> pd.DataFrame:
    try:
        return pd.read_csv(path)
    except FileNotFoundError:
        raise ResultsError(f"{path}: missing") from None
    except pd.errors.EmptyDataError:
        return pd.DataFrame()
    except (pd.errors.ParserError, UnicodeDecodeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ResultsError(f"{path}: not a readable CSV: {first}") from None


def _require(summary: dict, keys: tuple[str, ...], where: Path) -> None:
    for key in keys:
        if key not in summary:
            raise ResultsError(f"{where}: no {key!r} field (not a harness summary?)")


@dataclass
class RunResults:
    """A run directory: its summary and the time history of each method that has one.

    Attributes
    ----------
    path : pathlib.Path
        The directory.
    label : str
        How the report names this result (the directory name unless given).
    summary : dict
        ``summary.json``.
    histories : dict of str to pandas.DataFrame
        Per method, its ``<method>.csv`` (absent for a method whose file is missing).
    """

    path: Path
    label: str
    summary: dict
    histories: dict[str, pd.DataFrame] = field(default_factory=dict)

    kind = "run"

    @property
    def runs(self) -> list[dict]:
        """The per-method entries of the summary."""
        return self.summary["runs"]

    @property
    def methods(self) -> list[str]:
        """The methods, in run order."""
        return [r["method"] for r in self.runs]


@dataclass
class CampaignResults:
    """A campaign directory: its summary, the per-case results and the case table.

    Attributes
    ----------
    path : pathlib.Path
        The directory.
    label : str
        How the report names this result.
    summary : dict
        ``summary.json``.
    results : pandas.DataFrame
        ``results.csv``: one row per (case_id, method).
    cases : pandas.DataFrame
        The case table (``case_id``, the drawn values, the per-case seed); empty if absent.
    """

    path: Path
    label: str
    summary: dict
    results: pd.DataFrame
    cases: pd.DataFrame
    # a report asks for a method's rows and verdicts many times: at 10^5 cases each is a copy
    # of the table, or a judgement of every row
    _rows: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _verdicts: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    kind = "campaign"

    @property
    def methods(self) -> list[str]:
        """The methods, in the order of the summary (else of the results table)."""
        per = self.summary.get("methods")
        if isinstance(per, dict) and per:
            return list(per)
        if "method" in self.results:
            return list(dict.fromkeys(self.results["method"]))
        return []

    def method_rows(self, method: str) -> pd.DataFrame:
        """The rows of ``results`` for `method` (one table, shared: do not modify it)."""
        if method not in self._rows:
            self._rows[method] = self.results[self.results["method"] == method]
        return self._rows[method]

    def verdicts(self, method: str) -> list[str]:
        """PASS/WARN/FAIL of each of `method`'s rows, by the gate's own judge, computed once.

        :func:`harness.results.gate.row_judgement`, as ``harness check`` decides: Table 1
        again from the row's numbers (a NaN is never a pass), the other requirements as
        recorded, read from the columns the judge reads
        (:func:`~harness.results.gate.judged_columns`). So the report's counts and the gate's
        exit code cannot disagree.
        """
        if method not in self._verdicts:
            rows = self.method_rows(method)
            bounds, replaced = self.summary["bounds"], replaced_ids(self.summary)
            read = rows[judged_columns(rows.columns)].to_dict("records")
            self._verdicts[method] = [row_judgement(r, bounds, replaced) for r in read]
        return self._verdicts[method]

    @property
    def has_histories(self) -> bool:
        """Whether the campaign saved its time histories (``--save-histories``)."""
        return (self.path / HISTORIES).is_dir()

    def case_history(self, case_id: int, method: str) -> pd.DataFrame | None:
        """The saved time history of one case and method, or None if it was not saved."""
        path = self.path / HISTORIES / f"case_{int(case_id):06d}_{method}.csv"
        return _read_csv(path) if path.is_file() else None


def select_methods(
    res: RunResults | CampaignResults, methods: Sequence[str]
) -> RunResults | CampaignResults:
    """`res` restricted to `methods` (``harness compare --methods``), in their order.

    Raises
    ------
    ResultsError
        None of `methods` is in `res`.
    """
    keep = [m for m in methods if m in res.methods]
    if not keep:
        raise ResultsError(
            f"{res.path}: --methods: none of {', '.join(methods)} in this result "
            f"(it has {', '.join(res.methods)})"
        )
    summary = dict(res.summary)
    if isinstance(res, RunResults):
        summary["runs"] = [r for m in keep for r in res.runs if r["method"] == m]
        hist = {m: h for m, h in res.histories.items() if m in keep}
        return RunResults(res.path, res.label, summary, hist)
    per = summary.get("methods")
    if isinstance(per, dict):
        summary["methods"] = {m: per[m] for m in keep if m in per}
    rows = res.results[res.results["method"].isin(keep)] if "method" in res.results else res.results
    return CampaignResults(res.path, res.label, summary, rows, res.cases)


def load_results(path: str | Path, label: str | None = None) -> RunResults | CampaignResults:
    """Read the run or campaign results in directory `path`.

    Parameters
    ----------
    path : str or pathlib.Path
        A directory written by ``harness run`` or ``harness campaign``.
    label : str, optional
        The name of this result in a comparison (default: the directory name).

    Returns
    -------
    RunResults or CampaignResults
        According to the summary's ``kind``.

    Raises
    ------
    ResultsError
        `path` is not a results directory, or a file in it is missing or malformed.
    """
    path = Path(path)
    if not path.is_dir():
        raise ResultsError(f"{path}: not a directory (expected a run or campaign results dir)")
    summary = read_summary(path)
    where = path / SUMMARY
    if not isinstance(summary, dict):
        raise ResultsError(f"{where}: expected a JSON object")
    label = label if label is not None else (path.resolve().name or str(path))
    kind = summary.get("kind", "run")
    if kind == "run":
        _require(summary, ("scenario", "bounds", "runs"), where)
        for i, run in enumerate(summary["runs"]):
            missing = [k for k in _RUN_FIELDS if k not in run]
            if missing:
                raise ResultsError(f"{where}: runs[{i}]: no {missing[0]!r} field")
        histories = {}
        for run in summary["runs"]:
            csv = path / f"{run['method']}.csv"
            if csv.exists():
                histories[run["method"]] = _read_csv(csv)
        return RunResults(path, label, summary, histories)
    if kind == "campaign":
        _require(summary, ("scenario", "bounds"), where)
        results = _read_csv(path / CAMPAIGN_RESULTS)
        for column in ("case_id", "method", "status"):
            if len(results) and column not in results:
                raise ResultsError(f"{path / CAMPAIGN_RESULTS}: no {column!r} column")
        cases = _read_csv(path / CASE_TABLE) if (path / CASE_TABLE).exists() else pd.DataFrame()
        return CampaignResults(path, label, summary, results, cases)
    raise ResultsError(f"{where}: unknown kind {kind!r} (expected 'run' or 'campaign')")
