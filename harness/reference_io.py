"""Reference-trajectory files: CSV (unit-suffixed columns, degrees) plus a JSON sidecar.

``<name>.csv`` holds one row per sample: ``t_s, h_m, v_mps, gamma_deg, m_kg, alpha_deg,
throttle, mach, q_kpa``. ``<name>.json`` records the final time and the generator settings, so
that ``harness reference SCENARIO`` can regenerate the same file.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from guidance.reference import Reference, ReferenceSettings
from harness.errors import ScenarioError
from harness.results import atomic_write_text
from harness.scenario import ReferenceGeneratorConfig

COLUMNS = ("t_s", "h_m", "v_mps", "gamma_deg", "m_kg", "alpha_deg", "throttle", "mach", "q_kpa")


def settings_from_config(cfg: ReferenceGeneratorConfig) -> ReferenceSettings:
    """The generator settings of a scenario's ``[reference.generator]`` table."""
    names = {f.name for f in dataclasses.fields(ReferenceSettings)}
    return ReferenceSettings(
        **{f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg) if f.name in names}
    )


def sidecar_path(csv_path: Path) -> Path:
    return csv_path.with_suffix(".json")


def write_reference(csv_path: Path, ref: Reference, settings: ReferenceSettings) -> None:
    """Write the CSV and its JSON sidecar atomically."""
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
    atomic_write_text(csv_path, frame.to_csv(index=False, float_format="%.10g"))
    meta = {
        "t_final_s": ref.t_final_s,
        "generator": {
            k: (list(v) if isinstance(v, tuple) else v)
            for k, v in dataclasses.asdict(settings).items()
        },
        "generator_units": "SI, radians",
        "result": ref.settings,
    }
    atomic_write_text(sidecar_path(csv_path), json.dumps(meta, indent=2) + "\n")


def read_reference(csv_path: Path) -> Reference:
    """Read a reference written by :func:`write_reference`.

    Raises
    ------
    ScenarioError
        If the file or its sidecar is missing or malformed.
    """
    side = sidecar_path(csv_path)
    try:
        frame = pd.read_csv(csv_path)
        meta = json.loads(side.read_text())
    except (OSError, ValueError) as exc:
        raise ScenarioError(csv_path, "reference.file", f"cannot read reference: {exc}") from None
    missing = [c for c in COLUMNS if c not in frame.columns]
    if missing:
        raise ScenarioError(csv_path, "reference.file", f"missing columns {missing}")
    x = np.column_stack(
        [frame["h_m"], frame["v_mps"], np.radians(frame["gamma_deg"]), frame["m_kg"]]
    )
    u = np.column_stack([np.radians(frame["alpha_deg"]), frame["throttle"]])
    t_final = float(meta["t_final_s"])
    t = frame["t_s"].to_numpy(float)
    if not (t[0] == 0.0 and t[-1] >= t_final and math.isfinite(t_final)):
        raise ScenarioError(csv_path, "reference.file", "time column must span [0, t_final_s]")
    return Reference(t_s=t, x=x, u=u, t_final_s=t_final, settings=meta.get("result", {}))
