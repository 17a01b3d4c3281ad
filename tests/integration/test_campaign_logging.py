"""A campaign records the EKF clip per case instead of printing a warning per run."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from harness.config.reference_io import read_reference
from harness.config.scenario import load_scenario
from harness.config.vehicle_data import load_ghame3
from harness.run.campaign import run_campaign
from harness.run.options import ExecutionOptions
from harness.sim.closed_loop import run_method

DENSE_AIR = Path(__file__).resolve().parents[2] / "scenarios" / "paper_dense_air.toml"


def test_clip_is_recorded_not_printed_in_a_campaign(tmp_path, caplog):
    scenario = load_scenario(DENSE_AIR)
    with caplog.at_level(logging.WARNING):
        run_campaign(
            scenario, tmp_path, options=ExecutionOptions(executor="serial"), samples=1,
            methods=["proposed"],
        )  # fmt: skip
    assert not [r for r in caplog.records if "at the clip" in r.getMessage()]
    table = pd.read_csv(tmp_path / "results.csv")
    assert table["beta_clipped_steps.dcd"].iloc[0] >= 1, "the clip is recorded in results.csv"
    # A single run still warns: the filter is removed when the case ends.
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        ref = read_reference(scenario.reference.file)
        run_method("proposed", scenario, load_ghame3(), ref, np.random.default_rng(scenario.seed))
    assert [r for r in caplog.records if "at the clip" in r.getMessage()]
