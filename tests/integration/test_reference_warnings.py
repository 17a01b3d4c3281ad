"""``harness reference`` reports a reference that misses its limits or targets (issue 17 item 19).

A 24 km start with the default targets (Mach 5 -> 7, +3.1 km, the 125 kPa design q) overshoots
to above Mach 9 before slowing to Mach 7 at the final time: the command still writes the file,
and says so on stderr and in the sidecar's ``warnings``. The shipped reference has none.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from guidance.reference import check_reference
from harness.config.reference_io import read_reference, settings_from_config
from harness.config.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def test_a_24_km_start_that_overshoots_mach_is_warned_in_output_and_sidecar(tmp_path):
    scenario = tmp_path / "start24.toml"
    scenario.write_text(
        'name = "start24"\n[reference]\nfile = "ref24.csv"\n[reference.generator]\nh0_m = 24000.0\n'
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "-m", "harness", "reference", str(scenario), "--quiet"],
        capture_output=True, text=True, env=env, cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, f"expected exit 0 (written, with warnings), got {proc.stderr}"
    assert "Mach 5.00 -> 7.00" in proc.stdout, proc.stdout
    frame = pd.read_csv(tmp_path / "ref24.csv")
    flown = frame[frame["t_s"] <= 250.0]
    i = int(flown["mach"].idxmax())
    mach_max, t_max = float(flown["mach"][i]), float(flown["t_s"][i])
    assert mach_max > 9.0, f"expected the 24 km reference to overshoot past Mach 9, got {mach_max}"
    warnings = [line for line in proc.stderr.splitlines() if line.startswith("warning: ")]
    assert warnings == [
        f"warning: reference: Mach {mach_max:.2f} at t = {t_max:.1f} s overshoots the target "
        f"Mach 7 by {mach_max - 7.0:.2f} (more than mach_overshoot_max 0.5)"
    ], proc.stderr
    meta = json.loads((tmp_path / "ref24.json").read_text())
    (finding,) = meta["warnings"]
    assert finding["check"] == "mach_overshoot" and finding["limit"] == 7.0, finding
    # the CSV holds 10 significant digits of the same Mach column
    np.testing.assert_allclose(
        [finding["value"], finding["t_s"]], [mach_max, t_max], rtol=1e-9,
        err_msg="sidecar warning vs the CSV's Mach peak",
    )  # fmt: skip


def test_the_shipped_reference_meets_its_generator_settings():
    scenario = load_scenario(ROOT / "scenarios" / "paper_comparison.toml")
    settings = settings_from_config(scenario.reference.generator)
    ref = read_reference(ROOT / "scenarios" / "paper_reference.csv")
    assert check_reference(ref, settings) == [], "the shipped reference has findings"
