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
