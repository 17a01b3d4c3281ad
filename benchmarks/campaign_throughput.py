r"""Campaign throughput: serial, the process pool and Dask, measured in one run, as ratios.

Runs the same campaign (the first ``--samples`` cases of a scenario's case table, point-mass
``proposed`` by default) three times in this process, one after the other: on the ``serial``
executor, on the ``process`` executor with ``--workers`` workers and on ``dask`` (a
``LocalCluster`` of as many single-threaded, preloaded worker processes), all with the
automatic batch size. For each it prints two rates:

- the wall rate: cases over the whole ``run_campaign`` wall (set-up, pool start-up, finish);
- the steady rate: cases after the first result over the time after it, what a campaign of
  10^5 cases runs at once its pool is up (the start-up is a fixed cost, see
  ``benchmarks/campaign_startup.py``),

and the ratio of each parallel rate to ``workers x`` the serial one (1.0: perfect scaling).
It checks that the runs of the same size gave the same ``results.csv`` apart from the timing
columns::

    python benchmarks/campaign_throughput.py scenarios/paper_montecarlo.toml --samples 2000 \
        --methods proposed --workers 2

``--parallel-samples N`` flies the parallel executors on a campaign of N cases (10^5 for the
issue's figure) against the serial rate of ``--samples`` cases: the serial rate is a per-case
cost, and 10^5 serial cases would take as long as the whole measurement. ``--keep DIR`` keeps
each campaign's folder (``DIR/<executor>``), for a report on it.

``--executors serial,dask,serial`` brackets the parallel run with two serial runs and takes the
serial rate as their mean: one core's speed drifts by 10-15 % over an hour on a shared VM, and a
serial rate taken only before a long parallel run can be off by that much.

``dask:defaults`` in ``--executors`` flies Dask with Dask's own polling intervals instead of
:data:`harness.run.executors.LOCAL_CLUSTER_SETTINGS`, for an A/B in one process::

    python benchmarks/campaign_throughput.py scenarios/paper_montecarlo.toml --samples 3000 \
        --executors serial,dask:defaults,dask,dask:defaults,dask,serial

``os.getloadavg()`` is printed before and after each run: on a machine whose cores other
people use, the parallel runs get less than ``workers`` cores and the ratio says so.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
from pathlib import Path
from unittest import mock

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from harness.config.scenario import load_scenario  # noqa: E402
from harness.run.campaign import run_campaign  # noqa: E402
from harness.run.options import ExecutionOptions  # noqa: E402

TIMING = ["wall_s", "guidance_step_ms.median", "guidance_step_ms.p95"]


def _load() -> str:
    return "/".join(f"{x:.2f}" for x in os.getloadavg())


@contextlib.contextmanager
def _settings(name: str):
    """``dask:defaults`` flies Dask with Dask's own polling, not the harness's settings."""
    if name != "dask:defaults":
        yield
        return
    from harness.run import executors

    with mock.patch.dict(executors.LOCAL_CLUSTER_SETTINGS, clear=True):
        yield


def main(argv: list[str] | None = None) -> int:
    """Run the three executors and print their rates; 0 when all gave the same results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument(
        "--parallel-samples", type=int, default=None, help="cases of the parallel runs"
    )
    parser.add_argument("--keep", type=Path, default=None, help="keep the campaigns here")
    parser.add_argument("--methods", default="proposed", help="comma-separated methods")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--executors", default="serial,process,dask", help="which to run (serial first)"
    )
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    methods = tuple(args.methods.split(","))
    names = args.executors.split(",")
    print(f"{os.cpu_count()} cores; load average (1/5/15 min) {_load()} at the start")
    parallel_samples = args.parallel_samples or args.samples
    rates: dict[str, list[tuple[float, float]]] = {}
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:
        for i, name in enumerate(names):
            label = name.replace(":", "-")
            out = (args.keep or Path(tmp)) / (label if name not in names[:i] else f"{label}{i}")
            before = _load()
            executor = name.partition(":")[0]
            workers = None if executor == "serial" else args.workers
            samples = args.samples if executor == "serial" else parallel_samples
            with _settings(name):
                s = run_campaign(
                    scenario, out, samples=samples, methods=methods, overwrite=True,
                    options=ExecutionOptions(executor=executor, workers=workers),
                )  # fmt: skip
            ex = s["execution"]
            n = ex["cases_run"]
            first = ex["first_result_s"] or 0.0
            steady = (n - 1) / (ex["run_s"] - first) if ex["run_s"] > first else float("nan")
            rates.setdefault(name, []).append((n / s["wall_s"], steady))
            tables.setdefault(samples, {})[out.name] = pd.read_csv(out / "results.csv").drop(
                columns=TIMING
            )
            print(
                f"{name:8s} x{ex['workers']}: {n} cases, wall {s['wall_s']:7.2f} s "
                f"(first result {first:.2f} s, batch up to {ex['batch']}), "
                f"wall rate {rates[name][-1][0]:7.2f}/s, steady rate {steady:7.2f}/s, "
                f"manifest {ex['manifest_s']:.2f} s, dispatch {ex['dispatch_s']:.2f} s; "
                f"load {before} -> {_load()}"
            )
    if "serial" in rates:
        wall0, steady0 = (sum(r) / len(r) for r in zip(*rates["serial"], strict=True))
        if len(rates["serial"]) > 1:
            print(f"serial: mean steady rate {steady0:.2f}/s over {len(rates['serial'])} runs")
        for name in dict.fromkeys(names):
            if name == "serial":
                continue
            for wall, steady in rates[name]:
                print(
                    f"{name}: {wall / (args.workers * wall0):.3f} of {args.workers} x serial "
                    f"(wall rates), {steady / (args.workers * steady0):.3f} (steady rates)"
                )
    same = True
    for size, by_name in tables.items():
        first, *rest = by_name
        agree = all(by_name[n].equals(by_name[first]) for n in rest)
        same &= agree
        if rest:
            verdict = "identical" if agree else "DIFFERENT"
            print(f"{size} cases: results {verdict} across {', '.join(by_name)}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
