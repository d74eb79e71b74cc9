"""scripts/sensitivity.py: one perturbed worker on one object, and a bad parameter name.

Cheap by construction (one trial in a fresh process, a few seconds); the subprocess is
bounded at 60 s.
"""

from __future__ import annotations

import importlib.util
import math
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "sensitivity.py"


def load_script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("sensitivity_script", SCRIPT)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_worker_one_parameter_one_object() -> None:
    sens = load_script()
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
    r = subprocess.run([sys.executable, str(SCRIPT), "--params", "NOPE"], capture_output=True,
                       text=True, env=env, timeout=60)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert "unknown parameter 'NOPE'" in lines[0] and "TUBE_LENGTH_GRIPPING" in lines[0]
    assert r.stdout == ""
