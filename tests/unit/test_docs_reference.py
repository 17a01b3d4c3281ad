"""The generated reference pages (docs/reference/) are current and say what the code does."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from harness.cli import docgen
from harness.cli.app import build_parser
from harness.config.scenario import scenario_from_dict
from harness.errors import ScenarioError

ROOT = Path(__file__).resolve().parents[2]


def _rows(page: str) -> dict[str, list[str]]:
    """First cell (without backticks) -> the row's cells, for every table row of a page."""
    out = {}
    for line in page.splitlines():
        if line.startswith("| `"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
            out[cells[0].strip("`")] = cells
    return out


def test_committed_pages_are_current():
    stale = docgen.stale_pages(ROOT)
    assert stale == [], (
        f"expected docs/reference/ to match the code, got stale {stale}: "
        "run `python -m harness.cli.docgen --write` and commit the result"
    )


def test_check_exits_1_listing_a_stale_page_and_write_repairs_it(tmp_path, capsys):
    assert docgen.main(["--write", "--root", str(tmp_path)]) == 0
    assert docgen.main(["--check", "--root", str(tmp_path)]) == 0
    page = tmp_path / "docs" / "reference" / "cli.md"
    page.write_text(page.read_text() + "\nhand edit\n")
    capsys.readouterr()
    assert docgen.main(["--check", "--root", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "docs/reference/cli.md" in err and "scenario-keys.md" not in err, err
    (tmp_path / "docs" / "reference" / "scenario-keys.md").unlink()
    assert docgen.main(["--check", "--root", str(tmp_path)]) == 1
    assert docgen.main(["--write", "--root", str(tmp_path)]) == 0
    assert docgen.main(["--check", "--root", str(tmp_path)]) == 0


def test_pages_are_reproducible():
    for make in docgen.PAGES.values():
        assert make() == make()


def test_every_results_field_is_described():
    missing = docgen.undocumented_fields()
    assert missing == [], f"expected every contract field in docgen.FIELD_DOCS, missing {missing}"


# The loader is the independent judge of what the scenario page says.


def test_every_loader_key_is_on_the_scenario_page_and_nothing_else():
    rows = _rows(docgen.scenario_keys_markdown())
    defaults = scenario_from_dict({}, "x.toml", require_reference=False).to_dict()

    def leaves(d, prefix=""):
        for k, v in d.items():
            if isinstance(v, dict) and v:  # a table (a key's default value is never a full table)
                yield from leaves(v, f"{prefix}{k}.")
            else:
                yield prefix + k

    expected = set(leaves(defaults))
    assert set(rows) == expected, (
        f"expected the page's keys to be the loader's: only on the page "
        f"{sorted(set(rows) - expected)}, only in the loader {sorted(expected - set(rows))}"
    )


@pytest.mark.parametrize(
    ("dotted", "file_value"),
    [
        ("guidance.horizon", 7),
        ("bounds.q_max_kpa", 150.0),
        ("bounds.alpha_max_deg", 21.0),
        ("mismatch.elevator_effectiveness", 1.0),
        ("plant.alpha_command_rate_dps", 5.0),
        ("reference.generator.alpha_init_deg", 3.7),
    ],
)
def test_page_default_is_the_loaders_default(dotted, file_value):
    rows = _rows(docgen.scenario_keys_markdown())
    shown = rows[dotted][1].strip("`")
    assert float(shown) == pytest.approx(file_value, rel=1e-12), (
        f"{dotted}: expected default {file_value}, page shows {shown}"
    )
    table, key = dotted.rsplit(".", 1)
    value = scenario_from_dict({}, "x.toml", require_reference=False).to_dict()
    for part in table.split("."):
        value = value[part]
    assert value[key] == pytest.approx(float(shown), rel=1e-12)


def test_dispersible_column_agrees_with_the_loader():
    rows = _rows(docgen.scenario_keys_markdown())
    refused = ("cannot be dispersed", "not a numeric scenario key")
    checked = 0
    for dotted, cells in rows.items():
        if "." not in dotted:
            continue
        data = {"campaign": {"dispersions": {dotted: {"dist": "normal", "mean": 0.0, "std": 1.0}}}}
        try:
            scenario_from_dict(data, "x.toml", require_reference=False)
            accepted = True
        except ScenarioError as exc:
            accepted = not any(r in str(exc) for r in refused)
        assert accepted == (cells[4] == "yes"), (
            f"{dotted}: page says dispersible={cells[4] == 'yes'}, loader accepts={accepted}"
        )
        checked += 1
    assert checked > 80


def test_cli_page_lists_every_command_and_option():
    page = docgen.cli_markdown()
    parser = build_parser()
    sub = next(a for a in parser._actions if hasattr(a, "choices") and a.choices)
    for name, p in sub.choices.items():
        assert f"\n## {name}\n" in page, f"expected a section for `harness {name}`"
        section = page.split(f"\n## {name}\n", 1)[1].split("\n## ", 1)[0]
        for action in p._actions:
            for opt in action.option_strings:
                if opt in ("-h", "--help", "-v", "--verbose"):
                    continue
                assert f"`{opt}`" in section, f"harness {name}: expected {opt} on the page"


def test_results_page_lists_the_contract_run_fields_in_order():
    from harness.results.contract import RUN_FIELDS

    page = docgen.results_fields_markdown()
    section = page.split("RUN_FIELDS`, in order:", 1)[1].split("\n\n", 2)[1]
    names = [line.split("`")[1] for line in section.splitlines() if line.startswith("| `")]
    assert names == list(RUN_FIELDS)


# The hand-written docs: the README's size and commands, links, and the paths they name.

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
CODE_PATH = re.compile(
    r"`((?:harness|guidance|reports|aircraft|tests|benchmarks|scenarios|docs)/[^`\s:(),*<]+)"
    r"(?::([A-Za-z_][A-Za-z0-9_]*))?"
)


def _slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    text = heading.strip().lower().replace("`", "")
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    return {
        _slug(line.lstrip("#"))
        for line in path.read_text(encoding="utf-8").splitlines()
        if line.startswith("#")
    }


def test_readme_is_short_and_installs_and_tests_as_ci_does():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    n = len(readme.splitlines())
    assert n <= 250, f"expected README.md of at most 250 lines, got {n}"
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    install = [line for line in ci if line.startswith("pip install")]
    assert install == ["pip install -e '.[test]' && pytest"], f".ci/run installs with {install}"
    assert f"\n{install[0]}\n" in readme, f"expected README.md to show `{install[0]}` as .ci/run"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_links_resolve(doc):
    text = doc.read_text(encoding="utf-8")
    broken = []
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target):
            continue  # http(s), mailto
        file_part, _, anchor = target.partition("#")
        dest = (doc.parent / file_part).resolve() if file_part else doc
        if not dest.exists():
            broken.append(f"{target} (no such file)")
        elif anchor and dest.is_file() and anchor not in _anchors(dest):
            broken.append(f"{target} (no heading #{anchor})")
    assert broken == [], f"{doc.relative_to(ROOT)}: broken links {broken}"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_named_paths_and_functions_exist(doc):
    text = doc.read_text(encoding="utf-8")
    missing = []
    for path, name in CODE_PATH.findall(text):
        path = path.rstrip(".")
        target = ROOT / path
        if not target.exists():
            missing.append(path)
        elif name and not re.search(
            rf"^\s*(def|class) {name}\b", target.read_text(encoding="utf-8"), re.M
        ):
            missing.append(f"{path}:{name}")
    assert missing == [], f"{doc.relative_to(ROOT)}: names that do not exist {missing}"


def test_unit_column_reads_the_suffix_as_the_schema_converts_it():
    """A key the loader converts (deg, kPa, deg/s) gets the same unit from its name's suffix."""
    from harness.config.scenario import Scenario
    from harness.config.schema import Key, Sub, schema_of

    def walk(cls):
        for file_key, (_, spec) in schema_of(cls).items():
            if isinstance(spec, Sub):
                yield from walk(spec.cls)
            elif isinstance(spec, Key) and spec.unit is not None:
                yield file_key, spec.unit.label

    pairs = list(walk(Scenario))
    assert len(pairs) > 15
    for file_key, label in pairs:
        assert docgen.unit_of_key(file_key) == label, f"{file_key}: expected unit {label}"
