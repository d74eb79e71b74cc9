"""The strict calibration (`params.STRICT_CALIBRATION`, ``BISTABLE_GRIPPER_PARAMS=strict``):
its constants against the solver and the bench they come from, and how a run carries it."""

from __future__ import annotations

import json
import os
import shutil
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

STRICT = params.calibration("strict")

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


def test_items_apply_in_order_a_factor_scales_what_came_before() -> None:
    """``strict,NAME*=F`` scales the strict value, two factors multiply, a later ``=`` wins
    (fresh processes: the module's own lines recompute what follows)."""
    probe = ("import json; from bistable_gripper import params as p; "
             "print(json.dumps([p.BEAM_THICKNESS, p.TUBE_LENGTH_CONTACT, p.WALL_THICKNESS]))")
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                       env=_env("strict,BEAM_THICKNESS*=1.2,TUBE_LENGTH_CONTACT*=2,"
                                "TUBE_LENGTH_CONTACT*=1.5,WALL_THICKNESS*=3,"
                                "WALL_THICKNESS=0.001"), timeout=120)
    assert r.returncode == 0, r.stderr
    beam, tube, wall = json.loads(r.stdout)
    assert beam == pytest.approx(1.2 * STRICT["BEAM_THICKNESS"], rel=1e-12)
    assert tube == pytest.approx(3.0 * params.TUBE_LENGTH_CONTACT, rel=1e-12)
    assert wall == 0.001
    with pytest.raises(ConfigError, match=r"unknown calibration 'loose'; valid: strict"):
        params.calibration("loose")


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
    from bistable_gripper.task.syringe_bench import BenchConfig, run_bench
    from bistable_gripper.task.trial import TrialConfig

    if os.environ.get(params.PARAMS_ENV):
        pytest.skip(f"{params.PARAMS_ENV} is set in this process")
    assert out["key"] != config_hash(TrialConfig(obj=PAPER_OBJECTS["centrifuge-tube"],
                                                 gap_m=0.04))
    default_end = run_bench(BenchConfig(block="dragon-skin-30")).phase_end_volume_m3[1]
    assert default_end is not None and default_end * 1e9 > 3500.0 + 100.0


def test_a_calibration_name_expands_in_place_and_later_items_win() -> None:
    items = params.parse_overrides("strict,BEAM_THICKNESS=0.002")
    assert items[:-1] == params.parse_overrides(params.STRICT_CALIBRATION)
    assert items[-1] == ("BEAM_THICKNESS", "=", 0.002)
    with pytest.raises(ConfigError, match=r"'stric' is not .* a calibration \(strict\)"):
        params.parse_overrides("stric")


_CONSOLE = shutil.which("bistable-gripper")


@pytest.mark.parametrize("argv", [
    [sys.executable, "-m", "bistable_gripper", "objects"],
    [sys.executable, "-mbistable_gripper", "objects"],
    pytest.param([_CONSOLE or "bistable-gripper", "objects"], marks=pytest.mark.skipif(
        _CONSOLE is None, reason="the console script is not installed"))])
@pytest.mark.parametrize(("value", "named"), [
    ("stric", "'stric' is not NAME=VALUE, NAME*=FACTOR or a calibration (strict)"),
    ("GRIPPING_SWEPT_AREA=-1", "'GRIPPING_SWEPT_AREA=-1' makes a constant computed from it "
                               "invalid")])
def test_a_bad_override_on_the_command_line_is_one_line_exit_2(argv: list[str], value: str,
                                                               named: str) -> None:
    r = subprocess.run(argv, capture_output=True, text=True, env=_env(value), timeout=120)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("bistable-gripper: error: ")
    assert named in lines[0]
    assert r.stdout == ""


@pytest.mark.parametrize("argv", [["-c", "import bistable_gripper"],
                                  ["SCRIPT", "-m", "bistable_gripper"]])
def test_a_library_import_with_a_bad_override_raises(argv: list[str], tmp_path: Path) -> None:
    """A program that imports the package (even one given ``-m bistable_gripper`` as its own
    arguments) gets the ConfigError, not the command line's exit."""
    script = tmp_path / "uses_it.py"
    script.write_text("import bistable_gripper\n")
    argv = [str(script) if a == "SCRIPT" else a for a in argv]
    r = subprocess.run([sys.executable, *argv], capture_output=True, text=True,
                       env=_env("stric"), timeout=120)
    assert r.returncode == 1 and "ConfigError" in r.stderr and "Traceback" in r.stderr


def test_the_trial_json_carries_the_strict_values() -> None:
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
    assert out["paper-cup"][1] < out["biscuit-pack"][1] < min(out[n][1] for n in PAPER_STIFF)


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


def test_every_command_json_names_its_model() -> None:
    """`pv-curve --json` under the strict calibration: the template's onset is the solver's
    (5.364 kPa, the predicted peak) and the JSON says which constants made it."""
    r = subprocess.run([sys.executable, "-m", "bistable_gripper", "pv-curve", "--json"],
                       capture_output=True, text=True, env=_env("strict"), timeout=120)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["params_overrides"] == STRICT
    c10 = get_material("dragon-skin-30").c10_pa
    assert out["peak_pressure_kpa"] * 1e3 == pytest.approx(STRICT["TEMPLATE_PEAK"] * c10,
                                                          rel=1e-4)
