"""Build report files: ``harness report`` (one result) and ``harness compare`` (several).

:func:`write_report` loads the results, builds the document once and renders it to each
requested format, writing every file atomically.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
from collections.abc import Sequence
from pathlib import Path

from harness.errors import HarnessError, ResultsError
from harness.results.io import atomic_write_text, atomic_writer
from reports.content import build_document
from reports.load import CampaignResults, RunResults, load_results, select_methods

__all__ = ["FORMATS", "default_output", "parse_formats", "parse_labels", "write_report"]

log = logging.getLogger(__name__)

#: The report formats, in the order they are written.
FORMATS = ("html", "pdf")


def parse_formats(value: str | None) -> tuple[str, ...]:
    """``"html,pdf"`` -> ``("html", "pdf")``; an unknown format is a one-line error."""
    if not value:
        return FORMATS
    names = tuple(dict.fromkeys(v.strip().lower() for v in value.split(",") if v.strip()))
    for name in names:
        if name not in FORMATS:
            raise HarnessError(f"--format: unknown format {name!r}; one of {', '.join(FORMATS)}")
    if not names:
        raise HarnessError(f"--format: expected one or more of {', '.join(FORMATS)}")
    return names


def parse_labels(value: str | None, n: int) -> list[str] | None:
    """``--labels a,b``: one unique label per result, or None for the default labels."""
    if value is None:
        return None
    labels = [v.strip() for v in value.split(",")]
    if len(labels) != n:
        raise HarnessError(
            f"--labels: expected {n} comma-separated labels (one per result), got {len(labels)}"
        )
    if any(not lab for lab in labels) or len(set(labels)) != len(labels):
        raise HarnessError(f"--labels: labels must be non-empty and distinct, got {value!r}")
    return labels


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write `data` to `path` atomically, through the harness's one atomic writer."""
    with atomic_writer(path) as fh:
        fh.buffer.write(data)  # the text layer stays empty; its flush flushes the bytes


def default_output(dirs: Sequence[Path]) -> Path:
    """Where a report goes without ``--out``.

    ``DIR/report`` for one result, else ``./comparison`` (the format's suffix is added).
    """
    return Path(dirs[0]) / "report" if len(dirs) == 1 else Path("comparison")


def _targets(out: Path, formats: Sequence[str]) -> dict[str, Path]:
    if out.is_dir():
        out = out / "report"
    if out.suffix.lower() in {f".{f}" for f in FORMATS}:
        out = out.with_suffix("")
    return {f: out.with_name(f"{out.name}.{f}") for f in formats}


def _unique_labels(dirs: Sequence[Path]) -> list[str]:
    names = [Path(d).resolve().name for d in dirs]
    if len(set(names)) == len(names):
        return names
    return [str(d) for d in dirs]  # e.g. a/results and b/results: the paths as given


def write_report(
    dirs: Sequence[str | Path],
    out: str | Path | None = None,
    formats: Sequence[str] = FORMATS,
    labels: Sequence[str] | None = None,
    methods: Sequence[str] | None = None,
    phone: bool = True,
) -> dict[str, Path]:
    """Build the report of one results directory, or the comparison of several.

    Parameters
    ----------
    dirs : sequence of str or pathlib.Path
        Run directories, or campaign directories (not mixed).
    out : str or pathlib.Path, optional
        Output path; each format's suffix replaces any ``.html``/``.pdf`` suffix, and an
        existing directory gets ``report.<format>`` inside. Default :func:`default_output`.
    formats : sequence of str
        Any of :data:`FORMATS`.
    labels : sequence of str, optional
        One label per directory (default: the directory names).
    methods : sequence of str, optional
        Report only these methods (``harness compare --methods``); each result keeps those
        it has.
    phone : bool
        Embed the phone version of each figure in the HTML (default); False draws each
        figure once, for a report read on a wide screen or as PDF.

    Returns
    -------
    dict of str to pathlib.Path
        The file written for each format.

    Raises
    ------
    ResultsError
        A directory is not a results directory, or runs are mixed with campaigns.
    """
    dirs = [Path(d) for d in dirs]
    if not dirs:
        raise ResultsError("no results directory given")
    labels = list(labels) if labels is not None else _unique_labels(dirs)
    from reports.ladder_content import ladder_report  # kind "ladder"
    from reports.reliability_content import reliability_report  # kind "reliability"
    from reports.verification import study_report  # margin, falsify, sensitivity

    report = ladder_report(dirs) or reliability_report(dirs) or study_report(dirs)
    if report is None:
        results: list[RunResults | CampaignResults] = [
            load_results(d, lab) for d, lab in zip(dirs, labels, strict=True)
        ]
        if methods:
            results = [select_methods(r, methods) for r in results]
    targets = _targets(Path(out) if out is not None else default_output(dirs), formats)
    if report is None:
        report = build_document(results)
    try:
        _render_all(report, targets, phone)
    finally:
        report.close()
    return targets


def _render(report, fmt: str, path: Path, phone: bool) -> None:
    if fmt == "html":
        from reports.html import render_html

        atomic_write_text(path, render_html(report, phone=phone))
    else:
        from reports.pdf import render_pdf

        _atomic_write_bytes(path, render_pdf(report))
    log.info("wrote %s", path)


def _render_all(report, targets: dict[str, Path], phone: bool) -> None:
    """Write each format; with two, the PDF in a forked child while this process writes the HTML.

    Drawing the figures is most of a report's time, and the two formats draw them apart, so
    two cores halve the wait (a campaign of 10^5 cases; issue 21). The child shares the built
    document by the fork (nothing is pickled) and sends back its exception, if any.
    """
    items = list(targets.items())
    if len(items) < 2 or (os.cpu_count() or 1) < 2 or "fork" not in mp.get_all_start_methods():
        for fmt, path in items:
            _render(report, fmt, path, phone)
        return
    (fmt_child, path_child), rest = items[-1], items[:-1]
    ctx = mp.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(
        target=_render_in_child, args=(send, report, fmt_child, path_child, phone), daemon=True
    )
    child.start()
    send.close()
    try:
        for fmt, path in rest:
            _render(report, fmt, path, phone)
    except BaseException:
        child.terminate()
        child.join()
        raise
    try:
        error = receive.recv()
    except EOFError:  # the child died without a word
        error = None
    child.join()
    if isinstance(error, BaseException):
        raise error
    if child.exitcode != 0:
        raise ResultsError(f"{path_child}: the {fmt_child} renderer died (exit {child.exitcode})")


def _render_in_child(send, report, fmt: str, path: Path, phone: bool) -> None:
    try:
        _render(report, fmt, path, phone)
    except BaseException as exc:  # noqa: BLE001 - handed to the parent, which raises it
        try:
            send.send(exc)
        except Exception:  # noqa: BLE001 - an exception that does not pickle
            send.send(ResultsError(f"{path}: {type(exc).__name__}: {exc}"))
        os._exit(1)
    send.send(None)
    send.close()
