"""The strict calibration (`params.STRICT_CALIBRATION`, ``BISTABLE_GRIPPER_PARAMS=strict``):
its constants against the solver and the bench they come from, and how a run carries it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from bistable_gripper import params
from bistable_gripper.exceptions import ConfigError
from bistable_gripper.physics.axisym import first_peak
from bistable_gripper.physics.materials import get_material
from bistable_gripper.physics.tables import derived_path

ROOT = Path(__file__).resolve().parent.parent

STRICT = {name: number for name, _, number in params.parse_overrides(params.STRICT_CALIBRATION)}

# In a fresh process with the strict calibration: the Dragon Skin 30 bench it was fitted
# on, and a trial config's store key.
PROBE = """
import json
from bistable_gripper import params
from bistable_gripper.runs.store import config_hash
from bistable_gripper.task.objects import PAPER_OBJECTS
from bistable_gripper.task.syringe_bench import BenchConfig, run_bench
from bistable_gripper.task.trial import TrialConfig
r = run_bench(BenchConfig(block="dragon-skin-30"))
key = config_hash(TrialConfig(obj=PAPER_OBJECTS["centrifuge-tube"], gap_m=0.04))
print(json.dumps({"kpa": r.pressure_at_reading_pa / 1e3, "end_m3": r.phase_end_volume_m3[1],
                  "overrides": params.OVERRIDES, "key": key}))
"""


def _env(overrides: str | None) -> dict[str, str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop(params.PARAMS_ENV, None)
    if overrides is not None:
        env[params.PARAMS_ENV] = overrides
    return env


def test_strict_names_two_fitted_constants_and_the_predicted_peak() -> None:
    assert set(STRICT) == {"TEMPLATE_PEAK", "GRIPPING_SWEPT_AREA", "BEAM_THICKNESS"}
    assert params.CALIBRATIONS["strict"] == params.STRICT_CALIBRATION


def test_strict_peak_is_the_solver_onset() -> None:
    """Predicted, not fitted: the solver's first pressure maximum of the paper's gripping
    chamber (45°, Dragon Skin 30) over C10, to the string's five digits."""
    path = derived_path("gripping", "dragon-skin-30", 45.0)
    peak = first_peak(path.pressure_pa)
    assert peak is not None
    onset_c10 = float(path.pressure_pa[peak]) / get_material("dragon-skin-30").c10_pa
    assert STRICT["TEMPLATE_PEAK"] == pytest.approx(onset_c10, rel=2e-5)


def test_strict_bench_meets_both_fitted_figures_and_keys_its_runs_apart() -> None:
    """The two fitted constants reproduce the two bench figures they were fitted on (14 kPa
    at 3500 mm^3, phase II ending there; the fit's rounding to five digits costs at most
    0.05 kPa and 2 mm^3), which the default's hand-set area does not; a trial config's
    store key changes with the calibration, so a resume does not mix two models."""
    r = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                       env=_env("strict"), timeout=300)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["overrides"] == STRICT
    assert out["kpa"] == pytest.approx(14.0, abs=0.05)
    assert out["end_m3"] * 1e9 == pytest.approx(3500.0, abs=2.0)
    from bistable_gripper.runs.store import config_hash
    from bistable_gripper.task.objects import PAPER_OBJECTS
    from bistable_gripper.task.trial import TrialConfig

    if os.environ.get(params.PARAMS_ENV):
        pytest.skip(f"{params.PARAMS_ENV} is set in this process")
    assert out["key"] != config_hash(TrialConfig(obj=PAPER_OBJECTS["centrifuge-tube"],
                                                 gap_m=0.04))


def test_a_calibration_name_expands_in_place_and_later_items_win() -> None:
    items = params.parse_overrides("strict,BEAM_THICKNESS=0.002")
    assert items[:-1] == params.parse_overrides(params.STRICT_CALIBRATION)
    assert items[-1] == ("BEAM_THICKNESS", "=", 0.002)
    with pytest.raises(ConfigError, match=r"'stric' is not .* a calibration \(strict\)"):
        params.parse_overrides("stric")


@pytest.mark.parametrize("argv", [["-m", "bistable_gripper", "objects"]])
def test_a_bad_override_on_the_command_line_is_one_line_exit_2(argv: list[str]) -> None:
    r = subprocess.run([sys.executable, *argv], capture_output=True, text=True,
                       env=_env("stric"), timeout=120)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("bistable-gripper: error: ")
    assert "'stric'" in lines[0] and "strict" in lines[0]
    assert r.stdout == ""


def test_a_library_import_with_a_bad_override_raises() -> None:
    r = subprocess.run([sys.executable, "-c", "import bistable_gripper"], capture_output=True,
                       text=True, env=_env("stric"), timeout=120)
    assert r.returncode == 1 and "ConfigError" in r.stderr


def test_the_trial_json_names_the_calibration() -> None:
    r = subprocess.run([sys.executable, "-m", "bistable_gripper", "trial", "--object",
                        "centrifuge-tube", "--gap-mm", "40", "--json"],
                       capture_output=True, text=True, env=_env("strict"), timeout=300)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert res["params_overrides"] == STRICT
    assert res["outcome"] == "grasped"


def test_resuming_a_file_of_another_calibration_is_refused(tmp_path: Path) -> None:
    """A suite file written by the default model is not resumed under the strict one (its
    rows' keys are another run's): one line, exit code 2, the file untouched."""
    out = tmp_path / "s.jsonl"
    cmd = [sys.executable, "-m", "bistable_gripper", "suite", "--gap-mm", "40", "--sizes-mm",
           "30", "--shapes", "box", "--materials", "rigid", "--workers", "1", "--quiet",
           "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=_env(None), timeout=300)
    assert r.returncode == 0, r.stderr
    before = out.read_bytes()
    r = subprocess.run([*cmd, "--resume"], capture_output=True, text=True,
                       env=_env("strict"), timeout=300)
    assert r.returncode == 2
    (line,) = r.stderr.strip().splitlines()
    assert "not in this run" in line and "another calibration" in line
    assert out.read_bytes() == before


# The strict model's grasp predictions, in a fresh process: every paper object's outcome,
# hold, peak and snap, and the template's onset.
GRASP_PROBE = """
import json
from bistable_gripper.physics.chamber import make_law
from bistable_gripper.physics.pvcurve import pv_curve
from bistable_gripper.task.objects import PAPER_GAPS, PAPER_OBJECTS
from bistable_gripper.task.trial import TrialConfig, run_trial
out = {"onset_pa": pv_curve(make_law("gripping", "dragon-skin-30", 45.0)).peak_pressure_pa}
for name, obj in PAPER_OBJECTS.items():
    r = run_trial(TrialConfig(obj=obj, gap_m=PAPER_GAPS[name], record=False))
    out[name] = [r.outcome, r.hold_pressure_pa, r.peak_pressure_pa, r.snap_duration_s]
print(json.dumps(out))
"""


def test_the_strict_model_predicts_the_grasp_figures_the_default_meets() -> None:
    """Predictions of the two-fit model (README, "The strict calibration"): the onset inside
    the paper's 6 +- 1 kPa, all six objects grasped, each with a snap pressure above 6 kPa
    before a hold below it, the stiff ones within ~1 s, and the biscuit pack at the paper's
    4/6 of the stiff objects' hold (within 0.1, the default's test)."""
    from bistable_gripper.task.objects import PAPER_STIFF

    r = subprocess.run([sys.executable, "-c", GRASP_PROBE], capture_output=True, text=True,
                       env=_env("strict"), timeout=600)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert abs(out.pop("onset_pa") - 6.0e3) <= 1.0e3
    for name, (outcome, hold, peak, snap) in out.items():
        assert outcome == "grasped", name
        assert peak > 6.0e3 > hold, name
        if name in PAPER_STIFF:
            assert snap < 1.0, name
    stiff = sum(out[n][1] for n in PAPER_STIFF) / len(PAPER_STIFF)
    assert abs(out["biscuit-pack"][1] / stiff - 4.0 / 6.0) <= 0.1


def test_an_override_set_after_the_import_is_refused_before_workers_start(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Workers would import the strict model while this process keys and labels results
    with the one it imported: the pool refuses, naming the variable and both values."""
    from bistable_gripper.runs.backends import LocalPool

    if os.environ.get(params.PARAMS_ENV):
        pytest.skip(f"{params.PARAMS_ENV} is set in this process")
    monkeypatch.setenv(params.PARAMS_ENV, "strict")
    with pytest.raises(ConfigError, match=r"BISTABLE_GRIPPER_PARAMS is 'strict' but was ''"):
        LocalPool(2).run(abs, [1, 2], lambda i, v: None)
    monkeypatch.delenv(params.PARAMS_ENV)
    got: dict[int, int] = {}
    LocalPool(2).run(abs, [-1, -2], got.__setitem__)
    assert got == {0: 1, 1: 2}
