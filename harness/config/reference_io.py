"""Reference-trajectory files: CSV (unit-suffixed columns, degrees) plus a JSON sidecar.

``<name>.csv`` holds one row per sample: ``t_s, h_m, v_mps, gamma_deg, m_kg, alpha_deg,
throttle, mach, q_kpa``. ``<name>.json`` records the final time and the generator settings, so
that ``harness reference SCENARIO`` can regenerate the same file, and the ``warnings`` the
generator's check found (limits or targets the reference misses).
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from guidance.reference import Reference, ReferenceFinding, ReferenceSettings
from harness.config.scenario import ReferenceGeneratorConfig
from harness.errors import ScenarioError
from harness.results.io import atomic_write_text

COLUMNS = ("t_s", "h_m", "v_mps", "gamma_deg", "m_kg", "alpha_deg", "throttle", "mach", "q_kpa")
#: ``written_by`` of a sidecar: a reference the harness may overwrite.
WRITTEN_BY = "tmpsp-harness reference"
#: The altitudes of the atmosphere model (USSA1976, 0-86 km).
H_RANGE_M = (0.0, 86000.0)


def settings_from_config(cfg: ReferenceGeneratorConfig) -> ReferenceSettings:
    """The generator settings of a scenario's ``[reference.generator]`` table."""
    names = {f.name for f in dataclasses.fields(ReferenceSettings)}
    return ReferenceSettings(
        **{f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg) if f.name in names}
    )


def sidecar_path(csv_path: Path) -> Path:
    """The JSON sidecar beside a reference CSV: the same name with ``.json``."""
    return csv_path.with_suffix(".json")


def write_reference(
    csv_path: Path,
    ref: Reference,
    settings: ReferenceSettings,
    warnings: list[ReferenceFinding] | None = None,
) -> None:
    """Write the CSV and its JSON sidecar atomically.

    ``warnings`` (:func:`guidance.reference.check_reference`'s findings) go into the sidecar's
    ``warnings`` list, one dict per finding (``check``, ``t_s``, ``value``, ``limit``,
    ``message``); the list is written empty when there are none.
    """
    mach, q = ref.mach_q()
    frame = pd.DataFrame(
        {
            "t_s": ref.t_s,
            "h_m": ref.x[:, 0],
            "v_mps": ref.x[:, 1],
            "gamma_deg": np.degrees(ref.x[:, 2]),
            "m_kg": ref.x[:, 3],
            "alpha_deg": np.degrees(ref.u[:, 0]),
            "throttle": ref.u[:, 1],
            "mach": mach,
            "q_kpa": q / 1000.0,
        }
    )
    # The sidecar first: a crash between the two leaves a file the harness recognises as its own.
    csv_path = Path(csv_path)
    meta = {
        "t_final_s": ref.t_final_s,
        "generator": {
            k: (list(v) if isinstance(v, tuple) else v)
            for k, v in dataclasses.asdict(settings).items()
        },
        "generator_units": "SI, radians",
        "result": ref.settings,
        "warnings": [w.to_dict() for w in warnings or ()],
        "written_by": WRITTEN_BY,
    }
    atomic_write_text(sidecar_path(csv_path), json.dumps(meta, indent=2) + "\n")
    atomic_write_text(csv_path, frame.to_csv(index=False, float_format="%.10g"))


def harness_written(csv_path: Path) -> bool:
    """Whether `csv_path`'s sidecar identifies it as written by ``harness reference``.

    A sidecar with ``written_by`` is one; so is one of the format written before that field
    (``t_final_s``, ``generator``, ``generator_units``, ``result``).
    """
    try:
        meta = json.loads(sidecar_path(Path(csv_path)).read_text())
    except (OSError, ValueError):
        return False
    if not isinstance(meta, dict):
        return False
    if meta.get("written_by") == WRITTEN_BY:
        return True
    return {"t_final_s", "generator", "generator_units", "result"} <= set(meta)


def check_reference_target(scenario) -> Path:
    """The file ``harness reference`` may write for `scenario`, or a one-line refusal.

    The target must lie inside the scenario's folder, and an existing file there (the CSV or
    its sidecar) must have been written by the harness.

    Raises
    ------
    ScenarioError
        A target outside the scenario's folder (an absolute path is only read), or an existing
        file the harness did not write.
    """
    target = Path(scenario.reference.file)
    folder = Path(scenario.directory)
    if not target.is_relative_to(folder):
        raise ScenarioError(
            scenario.path,
            "reference.file",
            f"{target} is outside the scenario's folder {folder}; harness reference writes "
            "only beside its scenario (an absolute path elsewhere is read, never written)",
        )
    side = sidecar_path(target)
    if (target.exists() or side.exists()) and not harness_written(target):
        which = side if side.exists() else target
        raise ScenarioError(
            scenario.path,
            "reference.file",
            f"{which} exists and was not written by harness reference (no harness sidecar "
            f"{side.name}); not overwriting it: move it or name another file",
        )
    return target


def read_reference(csv_path: Path) -> Reference:
    """Read a reference written by :func:`write_reference`.

    Raises
    ------
    ScenarioError
        If the file or its sidecar is missing or malformed.
    """
    side = sidecar_path(csv_path)

    def bad(why: str, where: Path = csv_path) -> ScenarioError:
        return ScenarioError(where, "reference.file", why)

    try:
        frame = pd.read_csv(csv_path)
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise bad(f"cannot read reference: {' '.join(str(exc).split())}") from None
    try:
        meta = json.loads(side.read_text())
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise bad(f"cannot read the sidecar: {' '.join(str(exc).split())}", side) from None
    if not isinstance(meta, dict):
        raise bad("the sidecar must be a JSON object", side)
    t_final = meta.get("t_final_s")
    if isinstance(t_final, bool) or not isinstance(t_final, int | float):
        raise bad(f"t_final_s: expected a number, got {t_final!r}", side)
    missing = [c for c in COLUMNS if c not in frame.columns]
    if missing:
        raise bad(f"missing columns {missing}")
    if len(frame) < 2:
        raise bad(f"{len(frame)} data rows; a reference needs at least 2 samples")
    for column in COLUMNS:
        values = pd.to_numeric(frame[column], errors="coerce").to_numpy(float)
        bad_rows = np.flatnonzero(~np.isfinite(values))
        if bad_rows.size:
            i = int(bad_rows[0])
            raise bad(
                f"column {column}: row {i + 2} is not a finite number "
                f"({frame[column].iloc[i]!r}); {bad_rows.size} such rows"
            )
        frame[column] = values
    h = frame["h_m"].to_numpy()
    if h.min() < H_RANGE_M[0] or h.max() > H_RANGE_M[1]:
        raise bad(
            f"column h_m: altitudes {h.min():g} to {h.max():g} m leave the atmosphere model's "
            f"[{H_RANGE_M[0]:g}, {H_RANGE_M[1]:g}] m"
        )
    if (frame["v_mps"] <= 0).any() or (frame["m_kg"] <= 0).any():
        raise bad("columns v_mps and m_kg must be > 0")
    if not (np.diff(frame["t_s"].to_numpy()) > 0).all():
        raise bad("column t_s must increase strictly")
    x = np.column_stack(
        [frame["h_m"], frame["v_mps"], np.radians(frame["gamma_deg"]), frame["m_kg"]]
    )
    u = np.column_stack([np.radians(frame["alpha_deg"]), frame["throttle"]])
    t_final = float(t_final)
    t = frame["t_s"].to_numpy(float)
    if not (t[0] == 0.0 and t[-1] >= t_final and math.isfinite(t_final) and t_final > 0):
        raise bad("time column must span [0, t_final_s]")
    return Reference(t_s=t, x=x, u=u, t_final_s=t_final, settings=meta.get("result", {}))
