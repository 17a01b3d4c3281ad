"""The values a study flies are the scenario's: box and axis preflight, clipping, input errors.

Issue 17 items 1, 2 (the rule), 7 (tolerance), 8 (size limits), 9 (seeds, one-key boxes), 15
(resume by file, not path string). No flight here: the domain checks validate scenarios only,
and the engine's worker is replaced where a run's outcome matters.
"""

from __future__ import annotations

import logging
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import harness.studies.engine as engine
from harness.config.dispersions import MAX_CASES
from harness.config.scenario import load_scenario
from harness.errors import ScenarioError
from harness.results.contract import failed_row
from harness.run.options import ExecutionOptions
from harness.studies.domain import Domain, axis_end, input_error, study_box
from harness.studies.engine import Evaluation, Evaluator, StudyError, box_ends, check_size
from harness.studies.falsify import cma_search, de_search, run_falsify
from harness.studies.margin import margin_axes, margin_search, run_margin
from harness.studies.sensitivity import run_sensitivity

SERIAL = ExecutionOptions(executor="serial")
RESUME = ExecutionOptions(executor="serial", resume=True)

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "scenarios" / "paper_reference.csv"


def _scenario(tmp_path: Path, body: str, name: str = "s.toml"):
    path = tmp_path / name
    head = f'name = "{path.stem}"\nseed = 2023\nmethods = ["open_loop"]\n'
    path.write_text(head + f'[reference]\nfile = "{REFERENCE}"\n' + textwrap.dedent(body))
    return load_scenario(path)


NORMAL_BOX = """
[campaign.dispersions]
deviations.drho = { dist = "uniform", low = -0.1, high = 0.1 }
mismatch.sensor_noise_scale = { dist = "normal", mean = 1.5, std = 0.2 }
"""


# ----------------------------------------------------------------------- items 1-2: the rule


def test_a_normal_box_past_a_physical_limit_is_refused_naming_key_range_and_end(tmp_path):
    # mean - 3 std = 0.9, below sensor_noise_scale's schema range [1, 10].
    sc = _scenario(tmp_path, NORMAL_BOX)
    with pytest.raises(ScenarioError) as err:
        study_box(sc, Domain(sc), box_ends(sc), clip=False)
    text = str(err.value)
    assert "\n" not in text
    for part in ("mismatch.sensor_noise_scale", "0.9", "mean - 3 std", "from 1 to 2.1", "--clip"):
        assert part in text, f"expected {part!r} in the message: {text}"


def test_clip_cuts_the_box_to_the_schema_limit_exactly(tmp_path):
    sc = _scenario(tmp_path, NORMAL_BOX)
    box = study_box(sc, Domain(sc), box_ends(sc), clip=True)
    np.testing.assert_allclose(box.ends["mismatch.sensor_noise_scale"], (1.0, 1.5 + 0.6))
    assert box.ends["mismatch.sensor_noise_scale"][0] == 1.0, "cut exactly at the limit"
    assert box.ends["deviations.drho"] == (-0.1, 0.1), "an accepted key is left alone"
    assert len(box.notices) == 1 and "--clip" in box.notices[0], box.notices


def test_falsify_refuses_the_box_before_anything_flies(tmp_path):
    sc = _scenario(tmp_path, NORMAL_BOX)
    out = tmp_path / "f"
    with pytest.raises(ScenarioError, match="sensor_noise_scale"):
        run_falsify(sc, out, budget=2, options=SERIAL)
    assert not (out / "manifest.jsonl").exists(), "nothing may fly before the box is checked"


def test_sensitivity_refuses_the_box_before_anything_flies(tmp_path):
    sc = _scenario(tmp_path, NORMAL_BOX)
    out = tmp_path / "s"
    with pytest.raises(ScenarioError, match="sensor_noise_scale"):
        run_sensitivity(sc, out, samples=2, options=SERIAL)
    assert not (out / "manifest.jsonl").exists()


def test_a_jsbsim_only_axis_on_the_point_mass_plant_is_refused(tmp_path):
    # The old margin reported first_fail -1.25 m/s: the first value off 0 is not a scenario.
    sc = _scenario(tmp_path, "[margin]\nmismatch.wind_north_mps = { toward = -5.0 }\n")
    out = tmp_path / "m"
    with pytest.raises(ScenarioError) as err:
        run_margin(sc, out, seeds=1, options=SERIAL)
    assert "wind_north_mps" in str(err.value) and "only flown by the JSBSim plant" in str(err.value)
    assert not (out / "manifest.jsonl").exists()


def test_a_period_that_stops_dividing_the_step_is_refused_with_clip_or_not(tmp_path):
    # period_s from 1 toward 2 with the 0.1 s RK4 step: 1.03125 is refused, 1.5 accepted:
    # not one interval, so it cannot be cut either (the old margin said first_fail 1.28125).
    sc = _scenario(tmp_path, "[margin]\nguidance.period_s = { toward = 2.0, clip = true }\n")
    with pytest.raises(ScenarioError) as err:
        margin_axes(sc)
    assert "rk4_step_s" in str(err.value) and "not one interval" in str(err.value), err.value


def test_an_axis_past_the_schema_range_is_cut_with_clip_true(tmp_path):
    body = "[margin]\nmismatch.sensor_noise_scale = { from = 1.5, toward = 0.5, clip = true }\n"
    (axis,) = margin_axes(_scenario(tmp_path, body))
    assert axis["end"] == 1.0 and axis["clipped"], axis
    assert "cut to 1" in axis["notice"], axis["notice"]
    # Without clip, the schema refuses toward = 0.5 when the file loads.
    with pytest.raises(ScenarioError, match="toward"):
        _scenario(tmp_path, body.replace(", clip = true", ""), "noclip.toml")


def test_axis_end_on_a_synthetic_check():
    sc = type("S", (), {"path": "x.toml"})()

    def check(x: float) -> str | None:  # accepted up to 0.7 exactly
        return None if x <= 0.7 else "[t] k: above 0.7"

    end, notice = axis_end(sc, "t.k", check, 0.0, 1.0, clip=True, tolerance=0.01)
    assert 0.7 - 4 * np.spacing(0.7) <= end <= 0.7, f"expected the end at 0.7, got {end!r}"
    assert notice is not None
    with pytest.raises(ScenarioError, match="accepted from 0 to 0.7"):
        axis_end(sc, "t.k", check, 0.0, 1.0, clip=False, tolerance=0.01)
    assert axis_end(sc, "t.k", check, 0.0, 0.6, clip=False, tolerance=0.01) == (0.6, None)


def _fake_runs(monkeypatch, reason: str | None):
    """Replace the engine's worker: every run ok (robustness 0.5) or failed with `reason`."""

    def run_case(task):
        row = failed_row(task["methods"][0], reason) if reason else None
        if row is None:
            row = {
                "method": task["methods"][0],
                "status": "ok",
                "terminal": {"dh_m": 0.0, "dv_mps": 0.0, "dgamma_deg": 0.0},
                "q_max_kpa": 75.0,
                "violations": {"commanded": {"alpha": 0, "throttle": 0, "alpha_rate": 0}},
            }
        return {"case_id": task["case_id"], "seed": task["seed"], "rows": [row]}

    monkeypatch.setattr(engine, "run_case", run_case)


def test_a_run_refused_for_its_inputs_stops_the_study_and_is_not_recorded(tmp_path, monkeypatch):
    sc = _scenario(tmp_path, "")
    _fake_runs(monkeypatch, "ScenarioError: x.toml: [guidance] period_s: refused")
    ev = Evaluator(sc, tmp_path / "e", {"kind": "test"}, options=SERIAL)
    with pytest.raises(StudyError, match="an input error, not a failure of the law"):
        ev.evaluate([Evaluation.of({"deviations.drho": 0.1}, 1, "open_loop")])
    assert (tmp_path / "e" / "manifest.jsonl").read_text() == "", "nothing recorded"
    assert input_error("ScenarioError: bad") and not input_error("PlantFailure: ground impact")


def test_every_evaluation_is_validated_before_it_flies(tmp_path, monkeypatch):
    sc = _scenario(tmp_path, "")
    _fake_runs(monkeypatch, None)
    ev = Evaluator(sc, tmp_path / "e", {"kind": "test"}, options=SERIAL, domain=Domain(sc))
    assert ev.evaluate([Evaluation.of({"deviations.drho": 0.1}, 1, "m")])[0].passed
    with pytest.raises(ScenarioError, match="inertia_scale"):
        ev.evaluate([Evaluation.of({"mismatch.inertia_scale": 9.0}, 1, "m")])
    assert (tmp_path / "e" / "manifest.jsonl").read_text().count("\n") == 1


# ------------------------------------------------------------------- item 7: the bisection


def test_a_tolerance_below_the_float_resolution_is_refused(tmp_path):
    sc = _scenario(tmp_path, "[margin]\ndeviations.drho = { toward = 0.5, tolerance = 1e-300 }\n")
    with pytest.raises(ScenarioError, match="below what a float resolves"):
        margin_axes(sc)


def test_the_bisection_ends_even_with_a_tolerance_it_cannot_reach():
    search = margin_search(lambda x: [{"x": x}], [1], "m", 0.0, 1.0, 1e-300)
    batch, steps = search.send(None), 0
    try:
        while steps < 2000:  # the old loop never ended
            steps += 1
            x = dict(batch[0].values)["x"]
            r = 1.0 - x / 0.37
            row = {"status": "ok", "terminal": {"dh_m": 600.0}, "q_max_kpa": 1.0}
            batch = search.send([engine.Outcome(batch[0], row, r, "dh_m")])
    except StopIteration as stop:
        res = stop.value
    else:
        pytest.fail("the bisection did not end in 2000 steps")
    assert steps < 80, f"expected about 55 values (float resolution), got {steps}"
    assert res["last_pass"] <= 0.37 < res["first_fail"], res  # robustness 0 at 0.37 passes
    assert np.nextafter(res["last_pass"], 1.0) == res["first_fail"], "adjacent floats at the end"


# ------------------------------------------------------------------- item 8: size limits


def test_check_size_states_warns_and_refuses(tmp_path, caplog):
    sc = _scenario(tmp_path, "")
    assert check_size(sc, "margin", 12, "a x b") == "margin: a x b = 12 evaluations"
    with caplog.at_level(logging.WARNING):
        check_size(sc, "margin", 20_000, "many")
    assert "this will take long" in caplog.text
    with pytest.raises(StudyError, match=f"more than the {MAX_CASES}"):
        check_size(sc, "margin", MAX_CASES + 1, "too many")


def test_a_huge_margin_is_refused_from_its_count(tmp_path):
    # 10^6 seeds: the old margin drew them all (seconds) before flying 10^6 runs per value.
    sc = _scenario(tmp_path, "[margin]\ndeviations.drho = { toward = 0.3 }\n")
    tic = time.perf_counter()
    with pytest.raises(StudyError, match="evaluations, more than the 100000"):
        run_margin(sc, tmp_path / "o", options=SERIAL, seeds=10**6, last_digit=False)
    assert time.perf_counter() - tic < 5, "refused from the count, not after drawing"
    assert not (tmp_path / "o").exists(), "no study directory for a refused study"


# ------------------------------------------------------ item 9: any seed, a box of one key


def _unit(u, i):
    return Evaluation.of({f"k{j}": float(x) for j, x in enumerate(np.clip(u, 0, 1))}, i, "m")


def _drive(search, robust):
    n = 0
    try:
        batch = search.send(None)
        while True:
            n += len(batch)
            outs = [engine.Outcome(ev, {"status": "ok"}, robust(ev), "dh_m") for ev in batch]
            batch = search.send(outs)
    except StopIteration as stop:
        return stop.value, n


@pytest.mark.parametrize("search", [cma_search, de_search])
@pytest.mark.parametrize("seed", [0, 2**70])
def test_falsifiers_take_one_key_and_any_seed(search, seed):
    # One key, minimum at u = 0.8: both optimisers must get near it within the budget.
    outcomes, n = _drive(search(1, 30, seed, _unit), lambda ev: (ev.values[0][1] - 0.8) ** 2)
    assert n == 30 == len(outcomes), f"expected 30 evaluations, got {n}"
    assert all(len(o.evaluation.values) == 1 for o in outcomes), "one key per evaluation"
    best = min(o.robustness for o in outcomes)
    assert best < 1e-2, f"{search.__name__}: expected near 0 at u = 0.8, got {best}"


# -------------------------------------------------------- item 15: resume by file identity


def test_resume_accepts_the_same_scenario_by_another_path(tmp_path, monkeypatch):
    sc_dir = tmp_path / "scen"
    sc_dir.mkdir()
    _scenario(sc_dir, "")
    monkeypatch.chdir(sc_dir)
    relative = load_scenario("s.toml")
    out = tmp_path / "study"
    Evaluator(relative, out, {"kind": "t"}, options=SERIAL)
    (out / "manifest.jsonl").write_text("")
    monkeypatch.chdir(tmp_path)
    for path in (sc_dir / "s.toml", Path("scen") / "s.toml"):
        Evaluator(
            load_scenario(path),
            out,
            {"kind": "t"},
            options=RESUME,
        )
    other = tmp_path / "other.toml"
    other.write_text((sc_dir / "s.toml").read_text())
    with pytest.raises(StudyError, match="path"):
        Evaluator(
            load_scenario(other),
            out,
            {"kind": "t"},
            options=RESUME,
        )


@pytest.mark.parametrize(
    ("axis", "message"),
    [
        ("mismatch.inertia_scale = { toward = 9.0, clip = 1 }", "clip: expected true or false"),
        ("box_scale = { toward = -1.0, clip = true }", "expected a number >= 0"),
    ],
)
def test_the_margin_clip_parameter_is_checked(tmp_path, axis, message):
    with pytest.raises(ScenarioError, match=message):
        _scenario(tmp_path, f"[margin]\n{axis}\n" + NORMAL_BOX)
