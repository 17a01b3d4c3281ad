"""The layout of every report kind, as a browser and matplotlib lay it out.

Each kind (run, campaign, compare, margin, falsify, Morris, Sobol') is rendered to HTML and
loaded in headless Chromium (the system's ``chromium``, driven directly: ``--headless=new
--dump-dom`` on a page with a small measuring script) at 1280 px and at 390 px (a phone; the
report is loaded in a 390 px frame, since a headless window is never narrower than 500 px).
The test fails on horizontal scrolling of the page or of a table, an image wider than the
viewport or leaving it, a phone that is served the wide figure, and on any two text boxes of
a figure (page or phone version) that overlap once matplotlib draws it. Without a browser the
browser half is skipped with a message saying how to install one.
"""

from __future__ import annotations

import html as html_lib
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from harness.cli.app import main
from reports.build import write_report
from reports.content import build_document
from reports.ladder_content import ladder_report
from reports.layout import text_overlaps
from reports.load import load_results
from reports.reliability_content import reliability_report
from reports.style import figure_style
from reports.verification import study_report

ROOT = Path(__file__).resolve().parents[2]
WIDTHS = (1280, 390)
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

#: The measuring script: page and scroll-container widths, every image's box and source.
PROBE = """<script>
window.addEventListener('load', () => {
  const W = window.innerWidth, de = document.documentElement;
  const scrollers = [...document.querySelectorAll('.table-wrap, pre, dl, table')]
    .filter(e => e.scrollWidth > e.clientWidth + 1)
    .map(e => e.tagName + '.' + e.className + ' ' + e.scrollWidth + '>' + e.clientWidth);
  const imgs = [...document.images].map(i => { const r = i.getBoundingClientRect();
    return {alt: i.alt, left: r.left, right: r.right, width: r.width,
            phone: i.currentSrc !== i.src}; });
  const out = {innerWidth: W, scrollWidth: Math.max(de.scrollWidth, document.body.scrollWidth),
               scrollers: scrollers, imgs: imgs,
               figures: document.querySelectorAll('figure picture source').length};
  parent.postMessage(JSON.stringify(out), '*');
});
</script>"""
#: The frame page: the report at the given width; what the probe measured lands in its DOM.
FRAME = """<!DOCTYPE html><html><body style="margin:0">
<iframe src="report.html" style="width:{w}px;height:900px;border:0"></iframe>
<pre id="layout-probe"></pre>
<script>window.addEventListener('message', e => {{
  document.getElementById('layout-probe').textContent = e.data; }});</script>
</body></html>"""


def browser() -> str | None:
    """The system's Chromium (or Chrome) executable, or None."""
    return next((p for p in map(shutil.which, BROWSERS) if p), None)


def chromium_args(exe: str, profile: Path, width: int, height: int = 900) -> list[str]:
    """A headless, offline, throwaway-profile Chromium command line."""
    return [
        exe,
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--allow-file-access-from-files",
        f"--user-data-dir={profile}",
        f"--window-size={max(width, 500)},{height}",
        "--virtual-time-budget=20000",
    ]


def probe(report_html: Path, width: int, work: Path) -> dict:
    """Load `report_html` `width` px wide in headless Chromium and measure its layout."""
    exe = browser()
    assert exe is not None
    work.mkdir(parents=True, exist_ok=True)
    page = report_html.read_text(encoding="utf-8")
    # the report forbids scripts; the copy measured here allows the one measuring script
    page = page.replace("default-src 'none';", "default-src 'none'; script-src 'unsafe-inline';")
    (work / "report.html").write_text(page.replace("</body>", PROBE + "</body>"), "utf-8")
    (work / "frame.html").write_text(FRAME.format(w=width), "utf-8")
    cmd = [
        *chromium_args(exe, work / "profile", width),
        "--dump-dom",
        (work / "frame.html").as_uri(),
    ]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    m = re.search(r'<pre id="layout-probe">(.*?)</pre>', out.stdout, re.S)
    assert m and m.group(1).strip(), f"the probe did not report: {out.stderr[-800:]}"
    return json.loads(html_lib.unescape(m.group(1)))


# --------------------------------------------------------------------------------------------
# The studies (small: a few runs each), flown once per module through the CLI
# --------------------------------------------------------------------------------------------

STUDY_TOML = """name = "layout_study"
description = "A small study for the layout test"
seed = 2023
methods = ["proposed"]

[reference]
file = "{ref}"

[margin]
deviations.drho = {{ toward = 0.5, tolerance = 0.06 }}

[campaign]
seed = 3
methods = ["proposed"]

[campaign.dispersions]
deviations.drho = {{ dist = "uniform", low = -0.1, high = 0.1 }}
deviations.dcd = {{ dist = "uniform", low = -0.1, high = 0.1 }}
"""


@pytest.fixture(scope="module")
def study_dirs(tmp_path_factory) -> dict[str, Path]:
    """margin (1 axis, 1 seed), falsify (6 runs), Morris (2 trajectories), Sobol' (4 points)."""
    root = tmp_path_factory.mktemp("studies")
    scenario = root / "study.toml"
    scenario.write_text(STUDY_TOML.format(ref=(ROOT / "scenarios" / "paper_reference.csv")))
    common = ["--out", "", "--quiet", "--executor", "serial", "--methods", "proposed"]
    commands = {
        "margin": ["margin", "--seeds", "1"],
        "falsify": ["falsify", "--budget", "6"],
        "morris": ["sensitivity", "--method", "morris", "--samples", "2"],
        "sobol": ["sensitivity", "--method", "sobol", "--samples", "4"],
    }
    out = {}
    for name, cmd in commands.items():
        d = root / name
        args = [*cmd[:1], str(scenario), *cmd[1:], *common]
        args[args.index("--out") + 1] = str(d)
        assert main(args) == 0, f"harness {' '.join(args)} failed"
        out[name] = d
    return out


@pytest.fixture(scope="module")
def later_dirs(tmp_path_factory) -> dict[str, Path]:
    """The report kinds added after the layout test: a ladder (a 30 s flight) and a
    reliability study (a small subset simulation), both through the CLI."""
    root = tmp_path_factory.mktemp("later")
    ref_lines = (ROOT / "scenarios" / "paper_reference.csv").read_text().splitlines()
    kept = [ref_lines[0]] + [r for r in ref_lines[1:] if float(r.split(",")[0]) <= 45.0]
    (root / "short.csv").write_text("\n".join(kept) + "\n")
    meta = json.loads((ROOT / "scenarios" / "paper_reference.json").read_text())
    meta["t_final_s"] = 30.0
    (root / "short.json").write_text(json.dumps(meta))
    ladder = root / "ladder.toml"
    ladder.write_text(
        'name = "layout_ladder"\nseed = 7\nmethods = ["proposed"]\n[deviations]\n'
        'drho = 0.1\n[mismatch]\nsensor_noise_scale = 1.5\n[reference]\nfile = "short.csv"\n'
    )
    reliability = root / "rel.toml"
    reliability.write_text(
        f'name = "layout_rel"\nseed = 2023\nmethods = ["proposed"]\n[reference]\n'
        f'file = "{ROOT / "scenarios" / "paper_reference.csv"}"\n[campaign.dispersions]\n'
        'deviations.drho = { dist = "normal", mean = 0.0, std = 0.15 }\n'
        'deviations.dct = { dist = "normal", mean = 0.0, std = 0.05 }\n'
    )
    out = {"ladder": root / "lad", "reliability": root / "relout"}
    assert main(["ladder", str(ladder), "--out", str(out["ladder"]), "--quiet",
                 "--executor", "serial"]) == 0  # fmt: skip
    code = main(["reliability", str(reliability), "--budget", "300", "--samples-per-level",
                 "20", "--conditional-probability", "0.5", "--executor", "serial", "--out",
                 str(out["reliability"]), "--quiet"])  # fmt: skip
    assert code in (0, 1) and (out["reliability"] / "reliability.json").is_file()
    return out


@pytest.fixture(scope="module")
def kinds(run_dir, run_dir_b, campaign_dir, study_dirs, later_dirs) -> dict[str, list[Path]]:
    """Every report kind and the directories it is built from."""
    return {
        "run": [run_dir],
        "campaign": [campaign_dir],
        "compare": [run_dir, run_dir_b],
        **{k: [d] for k, d in study_dirs.items()},
        **{k: [d] for k, d in later_dirs.items()},
    }


KINDS = (
    "run", "campaign", "compare", "margin", "falsify", "morris", "sobol", "ladder", "reliability",
)  # fmt: skip


@pytest.fixture(scope="module")
def html_reports(kinds, tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("layout")
    return {k: write_report(d, root / k, formats=("html",))["html"] for k, d in kinds.items()}


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("width", WIDTHS)
def test_report_fits_the_viewport(kind, width, html_reports, tmp_path):
    if browser() is None:
        pytest.skip(
            "no Chromium on this machine (apt-get install -y chromium): the browser layout "
            "check is skipped; the figure text check still runs"
        )
    m = probe(html_reports[kind], width, tmp_path / f"{kind}-{width}")
    assert m["innerWidth"] == width, f"{kind}: expected a {width} px viewport, got {m}"
    assert m["scrollWidth"] <= width, (
        f"{kind} at {width} px scrolls sideways: content {m['scrollWidth']} px wide"
    )
    assert not m["scrollers"], f"{kind} at {width} px: boxes that scroll sideways: {m['scrollers']}"
    assert m["imgs"], f"{kind}: no figure measured"
    for img in m["imgs"]:
        assert img["width"] <= width and img["left"] >= 0 and img["right"] <= width + 0.5, (
            f"{kind} at {width} px: figure {img['alt']!r} is {img['width']:.0f} px wide at "
            f"{img['left']:.0f}-{img['right']:.0f}"
        )
        if width < 640:
            assert img["phone"], f"{kind} at {width} px: {img['alt']!r} is the page figure"


@pytest.mark.parametrize("kind", KINDS)
def test_figure_texts_never_overlap(kind, kinds):
    dirs = kinds[kind]
    report = (
        ladder_report(dirs)
        or reliability_report(dirs)
        or study_report(dirs)
        or build_document([load_results(d) for d in dirs])
    )
    try:
        assert report.figures, f"{kind}: no figures"
        with figure_style():
            for f in report.figures:
                for version, fig in (("page", f.figure), ("phone", f.phone())):
                    assert fig is not None, f"{kind}: {f.title!r} has no phone version"
                    clash = text_overlaps(fig)
                    assert not clash, f"{kind}: {f.title!r} ({version}): texts overlap: {clash}"
    finally:
        report.close()


def test_text_overlap_check_finds_a_collision():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2))
    ax = fig.add_subplot()
    ax.text(0.3, 0.5, "first label")
    ax.text(0.35, 0.5, "second label")  # 5 % of the axes further: the boxes overlap
    ax.text(0.3, 0.1, "apart")
    assert text_overlaps(fig) == [("first label", "second label")]
