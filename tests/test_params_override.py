"""The ``BISTABLE_GRIPPER_PARAMS`` override hook of `bistable_gripper.params` (fresh processes)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from bistable_gripper import params

ROOT = Path(__file__).resolve().parent.parent

# Prints the constants as the fresh process sees them, or the error's type and message.
PROBE = """
import json, sys
try:
    from bistable_gripper import params
except Exception as e:
    print(json.dumps({"error": type(e).__name__, "message": str(e)}))
    sys.exit(0)
print(json.dumps({n: getattr(params, n) for n in sys.argv[1:]}))
"""


def probe(overrides: str, *names: str) -> dict[str, object]:
    env = dict(os.environ, PYTHONPATH=str(ROOT), BISTABLE_GRIPPER_PARAMS=overrides)
    r = subprocess.run([sys.executable, "-c", PROBE, *names], capture_output=True, text=True,
                       env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    out: dict[str, object] = json.loads(r.stdout.strip().splitlines()[-1])
    return out


def test_float_override_derived_follow_and_tuple_scaling() -> None:
    out = probe("TUBE_LENGTH_GRIPPING=0.1, CONTACT_c=0.024,BEAM_SEGMENT_LENGTHS*=1.5",
                "TUBE_LENGTH_GRIPPING", "CONTACT_TRAVEL", "CONTACT_SWEPT_AREA",
                "CONTACT_CAVITY_VOLUME", "BEAM_SEGMENT_LENGTHS", "WALL_COMPLIANCE_FACTOR")
    assert out["TUBE_LENGTH_GRIPPING"] == 0.1
    assert out["CONTACT_TRAVEL"] == 0.024  # derived: CONTACT_TRAVEL = CONTACT_c
    assert math.isclose(float(out["CONTACT_SWEPT_AREA"]),  # type: ignore[arg-type]
                        params.CONTACT_SWEPT_AREA * params.CONTACT_TRAVEL / 0.024)
    assert math.isclose(float(out["CONTACT_CAVITY_VOLUME"]),  # type: ignore[arg-type]
                        params.CONTACT_CAVITY_VOLUME * 2.0)
    for got, base in zip(out["BEAM_SEGMENT_LENGTHS"], params.BEAM_SEGMENT_LENGTHS,  # type: ignore[call-overload]
                         strict=True):
        assert math.isclose(got, 1.5 * base)
    assert out["WALL_COMPLIANCE_FACTOR"] == params.WALL_COMPLIANCE_FACTOR  # untouched


def test_scaled_input_and_directly_overridden_derived() -> None:
    out = probe("GRIPPING_SWEPT_AREA*=1.2,CONTACT_TRAVEL=0.01", "CONTACT_SWEPT_AREA",
                "CONTACT_TRAVEL")
    assert out["CONTACT_TRAVEL"] == 0.01  # overridden itself: kept, and used downstream
    assert math.isclose(float(out["CONTACT_SWEPT_AREA"]),  # type: ignore[arg-type]
                        params.CONTACT_SWEPT_AREA * 1.2 * params.CONTACT_TRAVEL / 0.01)


def test_bad_name_lists_the_valid_names() -> None:
    out = probe("TUBE_LENGTH_GRIPING=0.1", "TUBE_LENGTH_GRIPPING")
    assert out["error"] == "ConfigError"
    msg = str(out["message"])
    assert "BISTABLE_GRIPPER_PARAMS" in msg and "'TUBE_LENGTH_GRIPING'" in msg
    closest = msg.split("closest first): ")[1].split(", ")
    assert closest[0] == "TUBE_LENGTH_GRIPPING"
    assert "WALL_COMPLIANCE_FACTOR" in closest and "CONTACT_c" in closest


def test_bad_values_are_config_errors() -> None:
    for text, words in (("PAD_MASS=heavy", "not a finite number"),
                        ("PAD_MASS*=nan", "not a finite number"),
                        ("BEAM_SEGMENT_LENGTHS=0.01", "is a tuple"),
                        ("PAD_MASS", "NAME=VALUE"),
                        ("TEMPLATE_BISTABLE*=2", "unknown constant")):  # nested: not a float
        out = probe(text, "PAD_MASS")
        assert out.get("error") == "ConfigError", (text, out)
        assert words in str(out["message"]), (text, out)


def test_without_overrides_nothing_changes_and_masses_follow_geometry() -> None:
    """No overrides: the module is as written. A geometry override reaches the masses
    and radii computed from it (the module's own lines recompute them)."""
    if os.environ.get(params.PARAMS_ENV):
        pytest.skip(f"{params.PARAMS_ENV} is set in this process")
    assert params.OVERRIDES == {}
    out = probe("WALL_THICKNESS*=2", "GRIPPING_MEMBRANE_MASS", "PAD_MASS", "CONTACT_PAD_MASS",
                "PAD_RADIUS")
    assert math.isclose(float(out["GRIPPING_MEMBRANE_MASS"]),  # type: ignore[arg-type]
                        2.0 * params.GRIPPING_MEMBRANE_MASS, rel_tol=1e-12)
    assert math.isclose(float(out["PAD_MASS"]),  # type: ignore[arg-type]
                        params.PAD_MASS + params.GRIPPING_MEMBRANE_MASS, rel_tol=1e-12)
    assert out["PAD_RADIUS"] == params.PAD_RADIUS  # not computed from the wall
