r"""Peak memory of a whole campaign: the driver plus every worker process, sampled.

Runs ``python -m harness campaign ARGS...`` as a child and samples the resident set size of its
whole process tree (driver, forkserver, workers) every ``--interval`` seconds with psutil,
then prints the peak of the sum and the peak of the driver alone::

    python benchmarks/campaign_memory.py -- scenarios/paper_montecarlo.toml --methods proposed \
        --workers 2 --out results/mem300 --quiet --overwrite

A sampled peak can miss a spike shorter than the interval; the campaign's own output follows.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

import psutil


def _tree_rss(proc: psutil.Process) -> tuple[int, int]:
    try:
        procs = [proc, *proc.children(recursive=True)]
    except psutil.NoSuchProcess:
        return 0, 0
    total = 0
    driver = 0
    for p in procs:
        try:
            rss = p.memory_info().rss
        except psutil.NoSuchProcess:
            continue
        total += rss
        if p.pid == proc.pid:
            driver = rss
    return total, driver


def main(argv: list[str] | None = None) -> int:
    """Run the campaign as a child and print its peak memory; returns its exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--interval", type=float, default=0.2, help="sampling period, s")
    parser.add_argument("campaign", nargs=argparse.REMAINDER, help="arguments of the campaign")
    args = parser.parse_args(argv)
    rest = [a for a in args.campaign if a != "--"]
    tic = time.perf_counter()
    child = subprocess.Popen([sys.executable, "-m", "harness", "campaign", *rest])
    proc = psutil.Process(child.pid)
    peak_total = peak_driver = 0
    n_procs = 0
    while child.poll() is None:
        total, driver = _tree_rss(proc)
        peak_total, peak_driver = max(peak_total, total), max(peak_driver, driver)
        try:
            n_procs = max(n_procs, 1 + len(proc.children(recursive=True)))
        except psutil.NoSuchProcess:
            pass
        time.sleep(args.interval)
    wall = time.perf_counter() - tic
    print(
        f"\nmemory: peak of the process tree {peak_total / 2**20:.0f} MiB "
        f"(up to {n_procs} processes), driver alone {peak_driver / 2**20:.0f} MiB; "
        f"wall {wall:.1f} s; exit {child.returncode}",
        file=sys.stderr,
    )
    return child.returncode


if __name__ == "__main__":
    raise SystemExit(main())
