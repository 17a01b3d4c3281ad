"""Run a scenario end to end: load, fly every method, store results, format the comparison."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

import numpy as np

from guidance.reference import Reference
from guidance.vehicle import GhameModel
from harness.config.scenario import Scenario, load_scenario
from harness.config.vehicle_data import load_ghame3
from harness.results.contract import PAPER_TABLE2, record_expectation, write_summary
from harness.results.io import atomic_write_text
from harness.results.verdict import row_verdict
from harness.run.header import summary_header
from harness.run.preflight import preflight
from harness.sim.closed_loop import RunResult, run_method


def prepare(path: str | Path) -> tuple[Scenario, GhameModel, Reference]:
    """Load and validate a scenario, the GHAME model and the scenario's reference."""
    scenario = load_scenario(path)
    ref = preflight(scenario)
    return scenario, load_ghame3(), ref


def run_and_store(
    scenario: Scenario,
    model: GhameModel,
    ref: Reference,
    out_dir: Path,
    methods: Iterable[str] | None = None,
    on_done: Callable[[RunResult], None] | None = None,
    compile_s: Mapping[str, float] | None = None,
) -> dict:
    """Fly each method and write ``out_dir/summary.json`` and ``out_dir/<method>.csv``.

    The summary is rewritten (atomically) after every method, so an interrupted run keeps the
    methods that finished.

    ``compile_s`` (from :func:`harness.run.warmup.warm_up`, run before) is recorded in each
    method's row as ``compile_s`` (0.0 when not given): the numba compile its warm-up paid,
    which is not in ``wall_s``.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = summary_header(scenario)
    for method in methods or scenario.methods:
        result = run_method(method, scenario, model, ref, np.random.default_rng(scenario.seed))
        atomic_write_text(
            out_dir / f"{method}.csv", result.to_pandas().to_csv(index=False, float_format="%.9g")
        )
        entry = result.summary(scenario.bounds)
        entry["compile_s"] = float((compile_s or {}).get(method, 0.0))
        summary["runs"].append(record_expectation(entry, scenario.expect.of(method)))
        write_summary(out_dir, summary)
        if on_done is not None:
            on_done(result)
    return summary


def _mark(value: float, limit: float) -> str:
    if value is None or not math.isfinite(value):
        return f"{'n/a':>9s} "
    return f"{value:9.3f}{' ' if abs(value) <= limit else '!'}"


def _gate(run: dict) -> str:
    met = run.get("meets_expectation", run.get("within_bounds"))
    return "met" if met else "NOT MET"


def format_table(summary: dict, paper: bool = True) -> str:
    """The Table 2 analogue: signed terminal errors, q_max, violations, timing, pass/fail.

    A ``!`` after a number marks a bound it breaks.
    """
    b = summary["bounds"]
    # compile_s: the first run's numba compile, shown only when a run paid one
    compiled = any(r.get("compile_s") for r in summary["runs"])
    head = (
        f"{'method':24s} {'status':6s} {'dh_m':>10s} {'dv_mps':>10s} {'dgamma_deg':>10s} "
        f"{'q_max_kpa':>10s} {'viol_cmd':>8s} {'viol_app':>8s} {'wall_s':>7s} "
        + (f"{'compile_s':>9s} " if compiled else "")
        + f"{'step_ms':>13s}  result expect  {'gate':>7s}"
    )
    lines = [
        f"bounds: |dh| <= {b['dh_m']:g} m, |dv| <= {b['dv_mps']:g} m/s, "
        f"|dgamma| <= {b['dgamma_deg']:g} deg, q <= {b['q_max_kpa']:g} kPa, "
        f"alpha in [{b['alpha_min_deg']:g}, {b['alpha_max_deg']:g}] deg, "
        f"throttle in [{b['throttle_min']:g}, {b['throttle_max']:g}], "
        f"|alpha rate| <= {b['alpha_rate_max_dps']:g} deg/s",
        head,
        "-" * len(head),
    ]
    for r in summary["runs"]:
        t = r["terminal"]
        q = r["q_max_kpa"]
        vc = sum(r["violations"]["commanded"].values())
        va = sum(r["violations"]["applied"].values())
        step = r["guidance_step_ms"]
        lines.append(
            f"{r['method']:24s} {r['status']:6s} {_mark(t['dh_m'], b['dh_m'])}"
            f"{_mark(t['dv_mps'], b['dv_mps'])}{_mark(t['dgamma_deg'], b['dgamma_deg'])}"
            f"{_mark(q, b['q_max_kpa'])}{vc:8d}{'!' if vc else ' '}{va:8d} {r['wall_s']:7.2f} "
            + (f"{r.get('compile_s') or 0.0:9.2f} " if compiled else "")
            + f"{step['median']:6.2f}/{step['p95']:6.2f}  {row_verdict(r)}"
            f"   {r.get('expect', 'within'):7s} {_gate(r):>7s}"
        )
        if r["status"] != "ok":
            lines.append(f"{'':24s} reason: {r['reason']}")
    if paper:
        lines.append("")
        lines.append("paper's Table 2 (Ou et al. 2023: another vehicle and scenario, for scale):")
        for name, (dh, dv, dg) in PAPER_TABLE2.items():
            lines.append(f"  {name:22s} dh {dh:9.2f} m   dv {dv:8.2f} m/s   dgamma {dg:6.3f} deg")
    return "\n".join(lines)
