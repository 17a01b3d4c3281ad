r"""The report of a large campaign: how long each step takes and how large the files are.

Builds the HTML and PDF report of a campaign directory as ``harness report`` does, timing
each step (reading the results, building the document and its figures, rendering the HTML
with its phone figures, rendering the PDF), and prints the sizes of the two files and the
process's peak resident memory::

    python benchmarks/report_scale.py results/paper_montecarlo --out /tmp/report

Issue 21 asks for under a minute and an HTML under 10 MB on 10^5 cases; the campaign of
``benchmarks/campaign_throughput.py --parallel-samples 100000 --keep DIR`` is one to run it on.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from harness.results.io import atomic_write_text  # noqa: E402
from reports.content import build_document  # noqa: E402
from reports.html import render_html  # noqa: E402
from reports.load import load_results  # noqa: E402
from reports.pdf import render_pdf  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    """Build the report of one campaign and print the time of each step; 0 on success."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results_dir", type=Path)
    parser.add_argument("--out", type=Path, default=Path("report_scale"), help="path stem")
    args = parser.parse_args(argv)
    steps: list[tuple[str, float]] = []
    tic = time.perf_counter()
    results = load_results(args.results_dir)
    steps.append(("read", time.perf_counter() - tic))
    n = len(results.results) if hasattr(results, "results") else len(results.runs)
    tic = time.perf_counter()
    report = build_document([results])
    steps.append(("document and figures", time.perf_counter() - tic))
    html, pdf = args.out.with_suffix(".html"), args.out.with_suffix(".pdf")
    try:
        tic = time.perf_counter()
        atomic_write_text(html, render_html(report))
        steps.append(("HTML (wide and phone figures)", time.perf_counter() - tic))
        tic = time.perf_counter()
        pdf.write_bytes(render_pdf(report))
        steps.append(("PDF", time.perf_counter() - tic))
    finally:
        report.close()
    total = sum(t for _, t in steps)
    print(f"{args.results_dir}: {n} result rows")
    for name, t in steps:
        print(f"  {name:32s} {t:7.2f} s")
    print(f"  {'total':32s} {total:7.2f} s")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"HTML {html.stat().st_size / 1e6:.2f} MB, PDF {pdf.stat().st_size / 1e6:.2f} MB, "
        f"peak RSS {peak:.0f} MiB"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
