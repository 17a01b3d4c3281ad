"""The record of a warm numba cache, read without importing numba (issue 21, start-up)."""

from __future__ import annotations

import os

import pytest

from harness.cli import warmup as cli_warmup
from harness.run import warm_record
from tests.fixtures.imports import imported_by


@pytest.fixture
def sources(tmp_path):
    folder = tmp_path / "core"
    folder.mkdir()
    for name in ("plant.py", "tables.py"):
        (folder / name).write_text(f"# {name}\n")
    return folder


def test_the_stamp_moves_with_what_numba_recompiles_for(sources):
    base = warm_record.stamp("point_mass", ["proposed", "mpsp"], sources)
    assert warm_record.stamp("point_mass", ["mpsp", "proposed", "mpsp"], sources) == base
    assert warm_record.stamp("jsbsim", ["proposed", "mpsp"], sources) != base
    assert warm_record.stamp("point_mass", ["proposed"], sources) != base
    plant = sources / "plant.py"
    st = plant.stat()
    os.utime(plant, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))  # numba's own key
    touched = warm_record.stamp("point_mass", ["proposed", "mpsp"], sources)
    assert touched != base
    plant.write_text("# plant.py, edited\n")
    os.utime(plant, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))
    assert warm_record.stamp("point_mass", ["proposed", "mpsp"], sources) not in (base, touched)


def test_a_recorded_warm_up_is_found_until_its_cache_folder_goes(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    assert not warm_record.is_warm("point_mass", ["proposed"])
    warm_record.record_warm("point_mass", ["proposed"])
    assert warm_record.is_warm("point_mass", ["proposed"])
    assert not warm_record.is_warm("point_mass", ["proposed", "open_loop"])
    for f in (tmp_path / "cache").iterdir():
        f.unlink()
    assert not warm_record.is_warm("point_mass", ["proposed"])


def test_a_read_only_cache_is_no_error(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/proc/no-cache-here")
    warm_record.record_warm("point_mass", ["proposed"])  # does not raise
    assert not warm_record.is_warm("point_mass", ["proposed"])


class _Scenario:
    class plant:  # noqa: N801 - the attribute path a Scenario has
        type = "point_mass"


def test_the_driver_warms_up_only_a_cache_no_warm_up_filled(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    calls = []

    def fake_compile_first(scenario, model, ref, methods, *, quiet=False):
        calls.append(list(methods))
        warm_record.record_warm(scenario.plant.type, methods)  # as the real one does
        return {}

    monkeypatch.setattr(cli_warmup, "compile_first", fake_compile_first)
    cli_warmup.compile_once_for_workers(_Scenario(), None, ["proposed"], quiet=True)
    cli_warmup.compile_once_for_workers(_Scenario(), None, ["proposed"], quiet=True)
    cli_warmup.compile_once_for_workers(_Scenario(), None, ["open_loop"], quiet=True)
    assert calls == [["proposed"], ["open_loop"]]


def test_checking_the_record_imports_no_numba():
    code = "from harness.run.warm_record import is_warm\nis_warm('point_mass', ['proposed'])\n"
    assert imported_by(code) == []
    assert "numba" in imported_by("import harness.run.warmup")  # the probe sees an import
