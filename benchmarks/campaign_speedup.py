r"""Process-pool speed-up over serial, and the campaign overhead, measured in one run.

Runs the same campaign (the first ``--samples`` cases of a scenario's case table) with the
``serial`` executor and with the ``process`` executor, one after the other in this process,
and prints both wall times, the speed-up ratio, and each run's overhead (setup and sampling,
task dispatch, manifest appends, rebuilding results.csv and summary.json) as a fraction of its
wall time. It also checks that both gave the same results. Nothing here is asserted by a test::

    python benchmarks/campaign_speedup.py scenarios/paper_montecarlo.toml --samples 20 \
        --methods proposed --workers 2

The process wall time includes starting the pool (a second or two of imports per worker):
that is what a user waits for. On a shared machine both runs see the same neighbours only
roughly; repeat and quote the spread.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from harness.config.scenario import load_scenario  # noqa: E402
from harness.run.campaign import run_campaign  # noqa: E402
from harness.run.options import ExecutionOptions  # noqa: E402

TIMING = ["wall_s", "guidance_step_ms.median", "guidance_step_ms.p95"]


def main(argv: list[str] | None = None) -> int:
    """Run the campaign serially and on the pool; returns 0 when both gave the same results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--samples", type=int, default=20)
    parser.add_argument("--methods", default="proposed", help="comma-separated methods")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    methods = tuple(args.methods.split(","))
    walls, tables = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, workers in (("serial", None), ("process", args.workers)):
            out = Path(tmp) / name
            s = run_campaign(
                scenario, out, samples=args.samples, methods=methods,
                options=ExecutionOptions(executor=name, workers=workers),
            )  # fmt: skip
            ex = s["execution"]
            walls[name] = s["wall_s"]
            tables[name] = pd.read_csv(out / "results.csv").drop(columns=TIMING)
            print(
                f"{name:8s} x{ex['workers']}: wall {s['wall_s']:7.2f} s, "
                f"{s['cases_per_s']:.3f} cases/s, overhead {ex['overhead_s']:.3f} s "
                f"({100 * ex['overhead_fraction']:.2f} %: setup {ex['setup_s']:.3f}, dispatch "
                f"{ex['dispatch_s']:.3f}, manifest {ex['manifest_s']:.3f}, rebuild "
                f"{ex['rebuild_s']:.3f})"
            )
    same = tables["serial"].equals(tables["process"])
    print(
        f"speed-up process/serial: {walls['serial'] / walls['process']:.2f}x with "
        f"{args.workers} workers on {args.samples} cases of {', '.join(methods)}; "
        f"identical results: {same}"
    )
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
