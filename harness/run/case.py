"""One case of a campaign as a runnable scenario: ``harness case DIR CASE_ID [--out FILE]``.

The case's scenario is what the campaign's worker flew: the base scenario stored in
``DIR/campaign.json`` with the case's drawn values from ``DIR/cases.csv`` substituted and the
top-level ``seed`` set to the case's seed (:func:`harness.run.campaign.case_scenario_dict`), the
campaign's methods as its ``methods``. ``harness run`` on the written file flies the same
noise sequence through the same code, so it reproduces the case's numbers exactly.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

from harness.config.toml_writer import format_toml
from harness.results.io import atomic_write_text
from harness.run.campaign import (
    CASES,
    SETTINGS,
    CampaignError,
    absolute_paths,
    case_scenario_dict,
)

__all__ = ["absolute_paths", "case_scenario", "write_case"]


def _read_case(directory: Path, case_id: int) -> tuple[dict[str, float], int]:
    path = directory / CASES
    try:
        with open(path, newline="") as fh:
            for row in csv.DictReader(fh):
                if int(row["case_id"]) == case_id:
                    seed = int(row.pop("seed"))
                    row.pop("case_id")
                    return {k: float(v) for k, v in row.items()}, seed
    except FileNotFoundError:
        raise CampaignError(f"{path}: missing (not a campaign directory?)") from None
    except (KeyError, ValueError) as exc:
        raise CampaignError(f"{path}: not a case table ({exc})") from None
    raise CampaignError(f"{path}: no case {case_id}")


def case_scenario(directory: str | Path, case_id: int) -> dict[str, Any]:
    """The scenario (file units, as a dict) of case `case_id` of the campaign in `directory`.

    Parameters
    ----------
    directory : str or pathlib.Path
        A campaign directory (``campaign.json`` and ``cases.csv``).
    case_id : int
        The case.

    Returns
    -------
    dict
        The case's scenario: the stored base scenario with the drawn values and the case seed,
        the campaign's methods, no ``[campaign]`` table and file paths made absolute.

    Raises
    ------
    CampaignError
        A file is missing or malformed, or the case is not in the table.
    """
    directory = Path(directory)
    path = directory / SETTINGS
    try:
        settings = json.loads(path.read_text())
        base, base_path = settings["scenario"], Path(settings["path"])
        methods = settings["campaign"]["methods"]
    except FileNotFoundError:
        raise CampaignError(f"{path}: missing (not a campaign directory?)") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise CampaignError(f"{path}: not a campaign settings file ({exc})") from None
    values, seed = _read_case(directory, int(case_id))
    data = case_scenario_dict(base, values, seed)
    data.pop("campaign", None)
    data["methods"] = list(methods)
    data["name"] = f"{base.get('name', 'campaign')}_case_{int(case_id)}"
    data["description"] = (
        f"Case {int(case_id)} of the campaign in {directory} (seed {seed}; "
        + ", ".join(f"{k} = {v!r}" for k, v in values.items())
        + ")"
    )
    return absolute_paths(data, base_path.parent)


def write_case(directory: str | Path, case_id: int, out: str | Path | None = None) -> Path:
    """Write case `case_id` of a campaign as a scenario TOML file that ``harness run`` flies.

    Parameters
    ----------
    directory : str or pathlib.Path
        The campaign directory.
    case_id : int
        The case.
    out : str or pathlib.Path, optional
        The file to write (default ``DIR/case_<id>.toml``); never overwrites a file that is
        not a case scenario.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    CampaignError
        See :func:`case_scenario`; or `out` exists and is not a case this command wrote.
    """
    from harness.config.scenario import scenario_from_dict

    data = case_scenario(directory, case_id)
    target = Path(out) if out is not None else Path(directory) / f"case_{int(case_id)}.toml"
    header = f"# written by `harness case {directory} {int(case_id)}`\n"
    if target.exists() and not target.read_text().startswith("# written by `harness case"):
        raise CampaignError(f"{target}: exists and was not written by `harness case`; use --out")
    text = header + format_toml(data)
    scenario_from_dict(data, target)  # the case must load (it did in the campaign's worker)
    atomic_write_text(target, text)
    return target
