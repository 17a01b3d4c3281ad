r"""The client's peak memory at 10^5 cases without flying 10^5 cases: a resumed campaign.

Flying 10^5 point-mass cases takes a quarter of an hour on two free cores (hours on a shared
machine). What the client holds grows, if at all, with what it reads and writes per case: the
case table, the manifest index, the statistics and ``results.csv``. This benchmark writes a
campaign directory whose manifest already holds the first ``N - fly`` cases (records of a real
campaign, ``--source``, repeated under the new case ids), then runs ``harness campaign
--resume`` on it under :mod:`benchmarks.campaign_memory`: the client scans the 10^5-line
manifest, flies the last ``fly`` cases for real on the pool, and rebuilds ``results.csv`` and
``summary.json`` of all 10^5 cases, while the driver's resident set is sampled::

    python benchmarks/campaign_client_memory.py --source results/m1e3 --cases 100000 \
        --fly 1000 --out /tmp/m1e5 -- scenarios/paper_montecarlo.toml --methods proposed \
        --workers 2

The repeated records are a measuring device (their numbers are another case's): the summary
it ends with is not a result.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    """Write the pre-filled manifest and run the resumed campaign under the memory sampler."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", required=True, help="a finished campaign directory")
    parser.add_argument("--cases", type=int, default=100_000)
    parser.add_argument("--fly", type=int, default=1000, help="cases flown for real")
    parser.add_argument("--out", required=True, help="the campaign directory to write")
    parser.add_argument("campaign", nargs=argparse.REMAINDER, help="SCENARIO and its flags")
    args = parser.parse_args(argv)
    rest = [a for a in args.campaign if a != "--"]
    lines = (Path(args.source) / "manifest.jsonl").read_text().splitlines()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in ("manifest.jsonl", "campaign.json", "cases.csv", "results.csv", "summary.json"):
        (out / name).unlink(missing_ok=True)
    with open(out / "manifest.jsonl", "w") as fh:
        for i in range(args.cases - args.fly):
            record = json.loads(lines[i % len(lines)])
            record["case_id"] = i
            fh.write(json.dumps(record, separators=(",", ":")) + "\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    cmd = [
        sys.executable, str(ROOT / "benchmarks" / "campaign_memory.py"), "--interval", "0.5",
        "--", *rest, "--samples", str(args.cases), "--out", str(out), "--resume", "--quiet",
    ]  # fmt: skip
    return subprocess.run(cmd, env=env).returncode


if __name__ == "__main__":
    raise SystemExit(main())
