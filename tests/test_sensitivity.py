"""The sensitivity tool (``bistable-gripper sensitivity``): one perturbed worker on one
object, and a bad parameter name.

Cheap by construction (one trial in a fresh process, a few seconds); the subprocess is
bounded at 60 s.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

from bistable_gripper.tools import sensitivity as sens

ROOT = Path(__file__).resolve().parent.parent


def test_worker_one_parameter_one_object() -> None:
    res = sens.run_worker("TUBE_LENGTH_GRIPPING", 1.2, objects=("centrifuge-tube",),
                          timeout_s=60.0)
    assert "error" not in res, res
    assert res["name"] == "TUBE_LENGTH_GRIPPING" and res["factor"] == 1.2
    assert math.isclose(res["value"], 1.2 * 0.08)  # the worker saw the perturbed constant
    fig = res["objects"]["centrifuge-tube"]
    assert set(fig) >= {"outcome", "hold_kpa", "peak_kpa", "snap_s"}
    assert fig["outcome"] == "grasped"
    for key in ("hold_kpa", "peak_kpa"):
        assert math.isfinite(fig[key]) and fig[key] > 0, fig
    assert res["bench"] == {} and res["edges"] == {}
    assert sens.flatten(res)["hold_kpa:centrifuge-tube"] == (fig["hold_kpa"], "grasped")


def test_unknown_parameter_is_one_line_exit_2() -> None:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-m", "bistable_gripper", "sensitivity", "--params",
                        "NOPE"], capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert "unknown parameter 'NOPE'" in lines[0] and "TUBE_LENGTH_GRIPPING" in lines[0]
    assert r.stdout == ""
