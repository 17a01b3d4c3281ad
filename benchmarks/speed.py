"""Before/after speed of the compiled core, side by side in one benchmark run.

Runs each figure in a fresh subprocess for the old checkout and for this one (``PYTHONPATH`` set
to each), alternating old/new figure by figure so that both see the same machine load, and
prints the figures and their ratios::

    python benchmarks/speed.py /path/to/old/checkout [--samples 300] [--repeat 5]
        [--skip runs,mc,ref,jsbsim] [--mc-repeat 3] [--cold]

Figures (issue 10's targets in brackets):

``step_ms``    median guidance step of ``proposed`` on paper_comparison [<= 0.1 ms]
``proposed_s`` wall of one ``proposed`` point-mass run [<= 30 ms]
``open_s``     wall of one ``open_loop`` run, the plant alone [<= 5 ms]
``mc_s``       ``paper_montecarlo``, its three methods, ``--samples`` cases, process executor with
               2 workers, wall including the pool start [300 cases: <= 15 s]; printed beside
               it, the runs' and the cases' walls summed (``results.csv`` ``wall_s``, the
               manifest's ``case_wall_s``) and halved, so the campaign's own share shows
``ref_s``      ``harness reference`` on paper_comparison's generator settings [<= 15 s]
``jsbsim_s``   ``proposed`` on ``jsbsim_nominal.toml``, 250 s of flight: the closed loop's wall
               (``wall_s``, after the aircraft is loaded and trimmed) [<= 0.35 s]; printed
               beside it, the whole call including the load and the trim

Run walls are the best of ``--repeat`` runs after one warm-up run in the same process (the first
call of the new code also loads the compiled kernels from numba's on-disk cache; the warm-up
takes that out, and ``--cold`` reports it separately). Nothing is asserted: timings on a shared
machine are noisy, so quote the load (printed) and prefer the ratios. Old and new must give the
same figures within round-off; the script prints the proposed run's terminal dh of both.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ("step_ms", "proposed_s", "open_s", "mc_s", "ref_s", "jsbsim_s")
TARGETS = {
    "step_ms": 0.1,
    "proposed_s": 0.030,
    "open_s": 0.005,
    "mc_s": 15.0,
    "ref_s": 15.0,
    "jsbsim_s": 0.35,
}

# Runs inside the subprocess, against whichever checkout is first on PYTHONPATH. It uses only
# API that exists before and after the core.
CHILD = r"""
import json, sys, time, tempfile
from pathlib import Path
import numpy as np
root, figure, repeat, samples = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
out = {}
t0 = time.perf_counter()
from harness.run.single import prepare
from harness.sim.closed_loop import run_method
out["import_s"] = time.perf_counter() - t0
if figure == "runs":
    sc, model, ref = prepare(root / "scenarios" / "paper_comparison.toml")
    for method, key in (("open_loop", "open_s"), ("proposed", "proposed_s")):
        t = time.perf_counter()
        r = run_method(method, sc, model, ref, np.random.default_rng(sc.seed))
        out["first_" + key] = time.perf_counter() - t
        walls, steps = [], []
        for _ in range(repeat):
            t = time.perf_counter()
            r = run_method(method, sc, model, ref, np.random.default_rng(sc.seed))
            walls.append(time.perf_counter() - t)
            steps.append(float(np.median(r.step_ms)))
        out[key] = min(walls)
        if method == "proposed":
            out["step_ms"] = min(steps)
            out["dh_m"] = r.terminal["dh_m"]
elif figure == "mc_s":
    from harness.run.campaign import run_campaign
    from harness.run.options import ExecutionOptions
    from harness.config.scenario import load_scenario
    sc = load_scenario(root / "scenarios" / "paper_montecarlo.toml")
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        s = run_campaign(
            sc, Path(tmp) / "mc", samples=samples,
            options=ExecutionOptions(executor="process", workers=2),
        )  # fmt: skip
        out["mc_s"] = time.perf_counter() - t
        out["mc_failed"] = s.get("n_failed", s.get("failed"))
        # Where the wall goes: the runs themselves (results.csv wall_s, the closed loop only),
        # the cases (manifest case_wall_s: the runs plus building each case in the worker).
        import csv, json
        with open(Path(tmp) / "mc" / "results.csv") as fh:
            out["mc_runs_s"] = sum(float(r["wall_s"] or 0) for r in csv.DictReader(fh))
        with open(Path(tmp) / "mc" / "manifest.jsonl") as fh:
            out["mc_cases_s"] = sum(json.loads(x)["case_wall_s"] or 0 for x in fh)
        out["mc_first_result_s"] = s["execution"].get("first_result_s")
elif figure == "jsbsim_s":
    sc, model, ref = prepare(root / "scenarios" / "jsbsim_nominal.toml")
    walls, calls = [], []
    for _ in range(repeat + 1):  # the first loads the aircraft files and the kernels
        t = time.perf_counter()
        r = run_method("proposed", sc, model, ref, np.random.default_rng(sc.seed))
        calls.append(time.perf_counter() - t)
        walls.append(r.wall_s)
    out["jsbsim_s"], out["jsbsim_call_s"] = min(walls[1:]), min(calls[1:])
    out["jsbsim_dh_m"] = r.terminal["dh_m"]
elif figure == "ref_s":
    from guidance.reference import generate_reference
    from harness.config.reference_io import settings_from_config
    from harness.config.scenario import load_scenario
    from harness.config.vehicle_data import load_ghame3
    sc = load_scenario(root / "scenarios" / "paper_comparison.toml", require_reference=False)
    t = time.perf_counter()
    r = generate_reference(load_ghame3(), settings_from_config(sc.reference.generator))
    out["ref_s"] = time.perf_counter() - t
    out["ref_final_h_m"] = float(r.x[-1, 0])
print("RESULT " + json.dumps(out))
"""


def run_child(checkout: Path, figure: str, repeat: int, samples: int, env_extra: dict) -> dict:
    """Run one figure in a subprocess with ``checkout`` first on PYTHONPATH."""
    # Each checkout flies its own scenario files (newer ones carry tables older code rejects).
    env = dict(os.environ, PYTHONPATH=str(checkout), **env_extra)
    proc = subprocess.run(
        [sys.executable, "-c", CHILD, str(checkout), figure, str(repeat), str(samples)],
        env=env,
        cwd=checkout,  # sys.path[0] is the working directory: it must not be this checkout
        capture_output=True,
        text=True,
        check=False,
    )
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[len("RESULT ") :])
    raise RuntimeError(f"{checkout} {figure} failed:\n{proc.stderr[-3000:]}")


def main(argv: list[str] | None = None) -> int:
    """Time each figure on the old checkout and on this one, and print them against targets."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old_checkout", type=Path, help="a checkout of the code before the core")
    parser.add_argument("--samples", type=int, default=300, help="Monte Carlo cases (300)")
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per run figure")
    parser.add_argument("--skip", default="", help="comma-separated: runs, mc, ref, jsbsim")
    parser.add_argument(
        "--mc-repeat", type=int, default=1, help="Monte Carlo runs per checkout (best wall kept)"
    )
    parser.add_argument(
        "--cold", action="store_true", help="also time the new code's first compile (empty cache)"
    )
    args = parser.parse_args(argv)
    skip = set(filter(None, args.skip.split(",")))
    old, new = args.old_checkout.resolve(), ROOT
    print(f"old {old}\nnew {new}\nload before: {os.getloadavg()[0]:.2f} (1-min average)")
    figures = [
        f
        for f, k in (("runs", "runs"), ("mc_s", "mc"), ("ref_s", "ref"), ("jsbsim_s", "jsbsim"))
        if k not in skip
    ]
    res: dict[str, dict] = {"old": {}, "new": {}}
    if args.cold:
        with tempfile.TemporaryDirectory() as cache:
            t = time.perf_counter()
            cold = run_child(new, "runs", 1, args.samples, {"NUMBA_CACHE_DIR": cache})
            total = time.perf_counter() - t
            warm = run_child(new, "runs", 1, args.samples, {"NUMBA_CACHE_DIR": cache})
        print(
            f"new, empty numba cache: first open_loop run {cold['first_open_s']:.2f} s, first "
            f"proposed run {cold['first_proposed_s']:.2f} s (whole process {total:.1f} s); "
            f"with the cache filled: {warm['first_open_s']:.3f} s and "
            f"{warm['first_proposed_s']:.3f} s"
        )
    for figure in figures:
        for _ in range(args.mc_repeat if figure == "mc_s" else 1):
            for label, checkout in (("old", old), ("new", new)):
                r = run_child(checkout, figure, args.repeat, args.samples, {})
                if figure != "mc_s" or r["mc_s"] < res[label].get("mc_s", float("inf")):
                    res[label].update(r)
    print(f"load after: {os.getloadavg()[0]:.2f}\n")
    print(f"{'figure':12s} {'old':>10s} {'new':>10s} {'old/new':>8s} {'target':>8s}  met")
    for f in FIGURES:
        if f not in res["new"]:
            continue
        a, b = res["old"][f], res["new"][f]
        print(
            f"{f:12s} {a:10.4f} {b:10.4f} {a / b:8.1f} {TARGETS[f]:8.3g}  "
            f"{'yes' if b <= TARGETS[f] else 'NO'}"
        )
    if "dh_m" in res["new"]:
        print(
            f"\nproposed dh_m: old {res['old']['dh_m']!r}, new {res['new']['dh_m']!r}; "
            f"first-call walls (new, cache warm): open_loop {res['new']['first_open_s']:.3f} s, "
            f"proposed {res['new']['first_proposed_s']:.3f} s; imports old "
            f"{res['old']['import_s']:.2f} s, new {res['new']['import_s']:.2f} s"
        )
    if "jsbsim_s" in res["new"]:
        print(
            f"JSBSim proposed, jsbsim_nominal: whole call (load, trim, flight) old "
            f"{res['old']['jsbsim_call_s']:.3f} s, new {res['new']['jsbsim_call_s']:.3f} s; "
            f"dh_m old {res['old']['jsbsim_dh_m']:.4f}, new {res['new']['jsbsim_dh_m']:.4f}"
        )
    if "mc_s" in res["new"]:
        print(
            f"Monte Carlo: {args.samples} cases x 3 methods, process executor, 2 workers, "
            f"best of {args.mc_repeat}"
        )
        for label in ("old", "new"):
            r = res[label]
            first = r.get("mc_first_result_s")
            print(
                f"  {label}: wall {r['mc_s']:.2f} s; runs {r['mc_runs_s']:.2f} s and cases "
                f"{r['mc_cases_s']:.2f} s summed over workers ({r['mc_runs_s'] / 2:.2f} s and "
                f"{r['mc_cases_s'] / 2:.2f} s per worker); beyond the cases "
                f"{r['mc_s'] - r['mc_cases_s'] / 2:.2f} s"
                + (f" (first result after {first:.2f} s)" if first is not None else "")
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
