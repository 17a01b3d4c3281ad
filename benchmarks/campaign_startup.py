r"""The fixed cost of a small campaign: every second of its wall, as the user waits for it.

Runs ``python -m harness campaign SCENARIO --samples N --workers W`` as a child ``--repeat``
times, times each from its launch to its exit, and prints that wall beside the phases the
summary's ``execution`` records (``startup_s``: interpreter, imports, scenario and preflight;
``setup_s``; ``first_result_s``; ``run_s``; ``finish_s``; ``flying_s``) and the fixed cost,
``wall - flying``::

    python benchmarks/campaign_startup.py scenarios/paper_montecarlo.toml --samples 40 \
        --workers 2 --repeat 3

It also prints ``os.getloadavg()`` before each run: on a shared machine the neighbours'
load moves every figure, so quote it with them.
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

PHASES = ("startup_s", "setup_s", "first_result_s", "run_s", "finish_s", "flying_s")


def main(argv: list[str] | None = None) -> int:
    """Run the campaign `--repeat` times and print its phases; returns the last exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--samples", type=int, default=40)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--executor", default="process")
    parser.add_argument("--methods", help="comma-separated methods (default: the scenario's)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument(
        "--root", default=str(ROOT), help="the checkout whose harness runs (default: this one)"
    )
    args = parser.parse_args(argv)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (args.root, env.get("PYTHONPATH")) if p)
    rc = 0
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            out = Path(tmp) / f"run{i}"
            cmd = [
                sys.executable, "-m", "harness", "campaign", str(Path(args.scenario).resolve()),
                "--samples", str(args.samples), "--workers", str(args.workers),
                "--executor", args.executor, "--out", str(out), "--quiet",
            ]  # fmt: skip
            if args.methods:
                cmd += ["--methods", args.methods]
            load = os.getloadavg()
            tic = time.perf_counter()
            done = subprocess.run(cmd, env=env, cwd=args.root, capture_output=True, text=True)
            rc = done.returncode
            wall = time.perf_counter() - tic
            if rc not in (0, 1):
                print(done.stderr[-2000:])
                return rc
            summary = json.loads((out / "summary.json").read_text())
            ex = summary["execution"]
            # flying from the manifest itself: the same figure for a checkout whose summary
            # does not record it
            records = (out / "manifest.jsonl").read_text().splitlines()
            flying = sum(json.loads(r)["case_wall_s"] for r in records) / ex["workers"]
            phases = ", ".join(f"{k} {ex[k]:.2f}" for k in PHASES if ex.get(k) is not None)
            print(
                f"run {i}: load {load[0]:.2f}; wall (launch to exit) {wall:.2f} s; "
                f"summary wall_s {summary['wall_s']:.2f} s; {phases}; flying {flying:.2f} s; "
                f"fixed cost (wall - flying) {wall - flying:.2f} s; "
                f"summary overhead_fraction {ex['overhead_fraction']:.3f}; exit {rc}"
            )
    return rc


if __name__ == "__main__":
    raise SystemExit(main())
