"""The T-MPSP QP with and without the compiled DAQP call (guidance/core/qp.py), closed loop.

A process whose daqp is not the tested series must say so once and fly ``daqp.solve``: the same
``proposed`` run, to the bit, as the compiled call.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from guidance.core import qp as core_qp

ROOT = Path(__file__).resolve().parents[2]

# A proposed run on paper_comparison, printed as JSON; with FAKE_DAQP_VERSION the version
# check at import sees another daqp series.
SCRIPT = """
import json, logging, os, sys
from importlib import metadata
fake = os.environ.get("FAKE_DAQP_VERSION")
if fake:
    real = metadata.version
    metadata.version = lambda name: fake if name == "daqp" else real(name)
logging.basicConfig(level=logging.WARNING, stream=sys.stderr, format="%(name)s: %(message)s")
import numpy as np
from guidance.core import qp
from harness.sim.closed_loop import run_method
from harness.run.single import prepare
sc, model, ref = prepare("scenarios/paper_comparison.toml")
r = run_method("proposed", sc, model, ref, np.random.default_rng(0))
out = {"available": qp.AVAILABLE, "status": r.status}
out.update(u_cmd=np.asarray(r.u_cmd).tolist(), x=np.asarray(r.x).tolist())
print(json.dumps(out))
"""


def _run(fake_version: str | None) -> tuple[dict, str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("FAKE_DAQP_VERSION", None)
    if fake_version:
        env["FAKE_DAQP_VERSION"] = fake_version
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT], cwd=ROOT, env=env, capture_output=True, text=True,
        timeout=600, check=True,
    )  # fmt: skip
    return json.loads(out.stdout), out.stderr


@pytest.mark.skipif(not core_qp.AVAILABLE, reason="compiled DAQP call unavailable here")
def test_fallback_to_daqp_solve_flies_the_same_run_and_says_so():
    compiled, log_compiled = _run(None)
    fallback, log_fallback = _run("0.12.0")
    assert compiled["available"] and not fallback["available"]
    assert "falls back to daqp.solve" not in log_compiled, log_compiled
    lines = [line for line in log_fallback.splitlines() if "falls back to daqp.solve" in line]
    assert lines == [
        "guidance.core.qp: daqp 0.12.0 is not the tested 0.11 series: the T-MPSP QP falls back "
        "to daqp.solve"
    ], log_fallback
    assert compiled["status"] == fallback["status"] == "ok"
    for key in ("u_cmd", "x"):
        np.testing.assert_array_equal(
            np.array(compiled[key]),
            np.array(fallback[key]),
            err_msg=f"{key}: compiled vs daqp.solve",
        )
