"""Command-line contract: JSON fields, plots, and bad input (exit 2, one line, no file)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def run(*args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "bistable_gripper", *args], capture_output=True,
                          text=True, env=env, timeout=300)


def test_pv_curve_json_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "pv.png"
    r = run("pv-curve", "--json", "--plot", str(png))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in ("chamber", "tilt_deg", "material", "peak_pressure_kpa", "valley_pressure_kpa",
                "negative_pressure", "enclosed_area_mj", "limit_points", "equilibrium", "snap"):
        assert key in out
    for path in ("equilibrium", "snap"):
        assert len(out[path]["volume_mm3"]) == len(out[path]["pressure_kpa"]) > 10
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bench_json_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "bench.png"
    r = run("bench-chamber", "--block", "ecoflex-00-30", "--volume-mm3", "3600", "--json",
            "--plot", str(png))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["block"] == "ecoflex-00-30"
    assert len(out["phase_end_volume_mm3"]) == 2
    assert len(out["volume_mm3"]) == len(out["pressure_kpa"])
    assert 1.5 <= out["pressure_at_3500_mm3_kpa"] <= 4.5
    assert png.stat().st_size > 10_000


BAD = [
    (("pv-curve", "--chamber", "lateral"), "lateral", "gripping, contact"),
    (("pv-curve", "--material", "rubber"), "rubber", "dragon-skin-30"),
    (("pv-curve", "--tilt-deg", "0"), "0", "(0, 90)"),
    (("pv-curve", "--tilt-deg", "90"), "90", "(0, 90)"),
    (("pv-curve", "--tilt-deg", "nan"), "nan", "(0, 90)"),
    (("pv-curve", "--tilt-deg", "abc"), "abc", "number"),
    (("bench-chamber", "--block", "granite"), "granite", "ecoflex-gel-2"),
    (("bench-chamber", "--block", "none", "--flow-mm3-per-s", "0"), "0", "> 0"),
    (("bench-chamber", "--block", "none", "--flow-mm3-per-s", "-5"), "-5", "> 0"),
    (("bench-chamber", "--block", "none", "--volume-mm3", "0"), "0", "> 0"),
    (("bench-chamber", "--block", "none", "--volume-mm3", "inf"), "inf", "finite"),
    (("bench-chamber", "--block", "none", "--gap-mm", "nan"), "nan", "finite"),
]


@pytest.mark.parametrize(("args", "value", "choices"), BAD)
def test_bad_input(tmp_path: Path, args: tuple[str, ...], value: str, choices: str) -> None:
    png = tmp_path / "out.png"
    r = run(*args, "--plot", str(png))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert value in lines[0] and choices in lines[0]
    assert "Traceback" not in r.stderr
    assert not png.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("plot", ["out.jpg", "missing/out.png"])
def test_bad_plot_path(tmp_path: Path, plot: str) -> None:
    r = run("pv-curve", "--plot", str(tmp_path / plot))
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


TRIAL_FIELDS = ("outcome", "grasped", "triggered", "lift_height_mm", "trigger_time_s",
                "snap_duration_s", "peak_pressure_kpa", "hold_pressure_kpa", "volume_error_rel",
                "sim_time_s", "wall_time_s", "steps", "gap_mm", "object", "warnings")


def test_trial_json_follows_the_contract() -> None:
    r = run("trial", "--gap-mm", "40", "--object", "effervescent-tube", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in TRIAL_FIELDS:
        assert key in out, key
    assert out["outcome"] == "grasped" and out["grasped"] is True
    assert set(out["object"]) >= {"name", "shape", "size_mm", "stiffness_n_per_m", "mass_g"}
    assert out["object"]["name"] == "effervescent-tube" and out["gap_mm"] == 40.0
    assert out["warnings"] == [] and out["volume_error_rel"] <= 1e-9


def test_parametric_trial_reports_why_not() -> None:
    r = run("trial", "--gap-mm", "40", "--shape", "box", "--size-mm", "45", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["outcome"] == "too_large" and out["grasped"] is False
    assert out["object"]["shape"] == "box" and out["object"]["size_mm"] == 45.0


def test_objects_json_lists_the_catalogue() -> None:
    r = run("objects", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    names = [o["name"] for o in out["objects"]]
    assert names[:6] == ["centrifuge-tube", "effervescent-tube", "biscuit-pack", "black-box",
                         "paper-cup", "fish-oil-bottle"]
    assert all(o["description"] for o in out["objects"])
    assert out["parametric"]["shapes"] == ["cylinder", "box", "sphere"]


@pytest.mark.parametrize("suffix", [".json", ".csv"])
def test_suite_out_file_and_summary(tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"suite{suffix}"
    r = run("suite", "--gap-mm", "40", "--sizes-mm", "16", "30", "44", "--shapes", "box",
            "--materials", "rigid", "--workers", "2", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert res["trials"] == 3
    assert [row["outcome"] for row in res["rows"]] == ["too_small", "grasped", "too_large"]
    assert "lower edge" in r.stderr and "3 trials on 2 worker(s)" in r.stderr
    text = out.read_text()
    if suffix == ".csv":
        lines = text.strip().splitlines()
        assert lines[0].startswith("gap_mm,shape,material,size_mm,outcome") and len(lines) == 4
    else:
        assert json.loads(text)["rows"] == res["rows"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]  # no temporary left


BAD_TRIAL = [
    (("trial", "--gap-mm", "40", "--object", "teacup"), "teacup", "centrifuge-tube"),
    (("trial", "--gap-mm", "40", "--shape", "cone", "--size-mm", "30"), "cone", "cylinder"),
    (("trial", "--gap-mm", "40", "--shape", "box"), "--size-mm", "--size-mm"),
    (("trial", "--gap-mm", "40"), "--object", "cylinder"),
    (("trial", "--gap-mm", "0", "--object", "paper-cup"), "0", "> 0"),
    (("trial", "--gap-mm", "300", "--object", "paper-cup"), "300", "[25, 150]"),
    (("trial", "--gap-mm", "nan", "--object", "paper-cup"), "nan", "finite"),
    (("trial", "--gap-mm", "40", "--shape", "box", "--size-mm", "-3"), "-3", "> 0"),
    (("trial", "--gap-mm", "40", "--shape", "box", "--size-mm", "300"), "300", "[5, 200]"),
    (("trial", "--gap-mm", "40", "--shape", "box", "--size-mm", "30", "--mass-g", "5000"),
     "5000", "at most 2000"),
    (("trial", "--gap-mm", "40", "--shape", "box", "--size-mm", "30", "--material", "wood"),
     "wood", "ecoflex-00-30"),
    (("trial", "--gap-mm", "40", "--shape", "box", "--size-mm", "30", "--stiffness-n-per-m",
      "inf"), "inf", "finite"),
    (("trial", "--gap-mm", "40", "--object", "paper-cup", "--timestep-ms", "0"), "0", "> 0"),
    (("trial", "--gap-mm", "40", "--object", "paper-cup", "--integrator", "verlet"), "verlet",
     "implicitfast"),
    (("suite", "--shapes", "cone"), "cone", "cylinder"),
    (("suite", "--materials", "steel"), "steel", "rigid"),
    (("suite", "--workers", "0"), "0", ">= 1"),
    (("suite", "--backend", "ray"), "ray", "local"),
    (("suite", "--sizes-mm", "nan"), "nan", "finite"),
]


@pytest.mark.parametrize(("args", "value", "choices"), BAD_TRIAL)
def test_bad_trial_and_suite_input(tmp_path: Path, args: tuple[str, ...], value: str,
                                   choices: str) -> None:
    out = tmp_path / "out.json"
    extra = ("--out", str(out)) if args[0] == "suite" else ()
    r = run(*args, *extra)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert value in lines[0] and choices in lines[0], lines[0]
    assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("path", ["out.txt", "missing/out.json"])
def test_bad_suite_out_path(tmp_path: Path, path: str) -> None:
    r = run("suite", "--out", str(tmp_path / path))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
