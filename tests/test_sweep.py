"""``sweep --spec FILE.toml``: parsing, points, bad files, a run with its table and plot."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from bistable_gripper.exceptions import ConfigError, InvalidNameError
from bistable_gripper.runs.store import config_hash
from bistable_gripper.runs.sweep import RIGID, Range, load_spec, parse_spec

ROOT = Path(__file__).resolve().parent.parent


def run(*args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "bistable_gripper", *args], capture_output=True,
                          text=True, env=env, timeout=300)


def test_product_of_lists_and_ranges() -> None:
    spec = parse_spec({"axes": {"gap_mm": [40, 100], "size_mm": {"start": 16, "stop": 44,
                                                                "num": 8},
                                "material": ["rigid", "ecoflex-00-30"], "friction": 0.5,
                                "seed": {"start": 0, "stop": 2, "num": 3}}})
    assert spec.swept() == ["gap_mm", "size_mm", "material", "seed"]
    trials = spec.trials()
    assert len(trials) == 2 * 8 * 2 * 3
    sizes = sorted({round(t.obj.size_m * 1e3, 6) for t in trials})
    assert sizes[0] == 16.0 and sizes[-1] == 44.0 and len(sizes) == 8
    assert {t.seed for t in trials} == {0, 1, 2}
    assert {t.obj.friction for t in trials} == {0.5}
    assert {t.obj.material for t in trials} == {None, "ecoflex-00-30"}
    assert len({config_hash(t) for t in trials}) == len(trials)


def test_log_range_stiffness_and_settings() -> None:
    spec = parse_spec({"axes": {"stiffness_n_per_m": {"start": 100, "stop": 1e5, "num": 4,
                                                      "log": True}},
                       "settings": {"hold_s": 0.5, "integrator": "discrete",
                                    "step_policy": "fixed"}})
    trials = spec.trials()
    ks = [t.obj.stiffness_n_per_m for t in trials]
    assert ks == pytest.approx([100.0, 1000.0, 1e4, 1e5])
    assert all(t.hold_time_s == 0.5 and t.integrator == "discrete"
               and t.step_policy == "fixed" for t in trials)
    with pytest.raises(ConfigError, match="step policy 'variable'; valid choices: adaptive"):
        parse_spec({"axes": {"size_mm": [20]}, "settings": {"step_policy": "variable"}})
    assert all(t.obj.material is None for t in trials)


def test_random_sample_is_seeded_and_inside_its_ranges() -> None:
    data = {"samples": 50, "sample_seed": 7,
            "axes": {"size_mm": {"start": 10, "stop": 50}, "shape": ["box", "sphere"],
                     "mass_g": {"start": 10, "stop": 500, "log": True},
                     "seed": {"start": 0, "stop": 9}}}
    a, b = parse_spec(data).points(), parse_spec(data).points()
    assert a == b and len(a) == 50
    assert all(10 <= p["size_mm"] <= 50 and 10 <= p["mass_g"] <= 500 for p in a)
    assert {p["shape"] for p in a} == {"box", "sphere"}
    assert all(isinstance(p["seed"], int) and 0 <= p["seed"] <= 9 for p in a)
    other = parse_spec({**data, "sample_seed": 8}).points()
    assert other != a
    assert isinstance(parse_spec(data).axes["size_mm"], Range)


@pytest.mark.parametrize("data,error,words", [
    ({"axes": {"gap": [40]}}, InvalidNameError, ["gap", "gap_mm", "size_mm"]),
    ({"axis": {"gap_mm": [40]}}, InvalidNameError, ["axis", "axes", "samples"]),
    ({"axes": {"material": ["steel"]}}, InvalidNameError, ["steel", RIGID, "ecoflex-00-30"]),
    ({"axes": {"chamber_material": "rigid"}}, InvalidNameError, ["rigid", "dragon-skin-30"]),
    ({"axes": {"shape": ["cone"]}}, InvalidNameError, ["cone", "cylinder"]),
    ({"axes": {"size_mm": {"start": 1, "end": 2}}}, InvalidNameError, ["end", "stop"]),
    ({"axes": {"size_mm": {"start": 10, "stop": 20}}}, ConfigError, ["size_mm", "num"]),
    ({"axes": {"size_mm": {"start": 20, "stop": 10, "num": 2}}}, ConfigError, ["stop"]),
    ({"axes": {"size_mm": ["big"]}}, ConfigError, ["size_mm", "'big'", "number"]),
    ({"axes": {"material": ["rigid"], "stiffness_n_per_m": [1e3]}}, ConfigError,
     ["material", "stiffness_n_per_m"]),
    ({"axes": {"gap_mm": [400]}}, ConfigError, ["gap_mm=400", "400"]),
    ({"axes": {"gap_mm": [40]}, "settings": {"hold": 1}}, InvalidNameError, ["hold", "hold_s"]),
    ({"axes": {"gap_mm": [40]}, "settings": {"integrator": "leapfrog"}}, ConfigError,
     ["leapfrog", "implicitfast"]),
    ({"axes": {}}, ConfigError, ["axes", "gap_mm"]),
    ({"axes": {"seed": [1.5]}}, ConfigError, ["seed", "integer"]),
    ({"samples": 0, "axes": {"gap_mm": [40]}}, ConfigError, ["samples", "0"]),
])
def test_bad_specs_name_the_key_and_the_choices(data: dict[str, object], error: type[Exception],
                                                words: list[str]) -> None:
    with pytest.raises(error) as exc:
        parse_spec(data, "s.toml").trials()  # type: ignore[arg-type]
    for w in words:
        assert w in str(exc.value), (w, str(exc.value))


def test_bad_spec_files_on_the_command_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[axes]\ngap_mm = [40\n")
    unknown = tmp_path / "unknown.toml"
    unknown.write_text('[axes]\nfriction = [0.5]\ncolour = ["red"]\n')
    out = tmp_path / "o.jsonl"
    for spec, words in ((bad, ["bad.toml", "TOML"]), (unknown, ["colour", "friction"]),
                        (tmp_path / "missing.toml", ["missing.toml", "no such file"]),
                        (tmp_path / "s.yaml", ["s.yaml", ".toml"])):
        r = run("sweep", "--spec", str(spec), "--out", str(out))
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1, r.stderr
        assert all(w in lines[0] for w in words), lines[0]
        assert "Traceback" not in r.stderr and not out.exists()
    good = tmp_path / "g.toml"
    good.write_text("[axes]\ngap_mm = 40\n")
    for args, words in ((["--out", str(tmp_path / "o.txt")], ["o.txt", ".jsonl"]),
                        (["--resume"], ["--resume", "--out"]),
                        (["--backend", "dask"], ["dask", "local, ray"]),
                        (["--ray-address", "x:1"], ["--ray-address", "--backend ray"])):
        r = run("sweep", "--spec", str(good), *args)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1, r.stderr
        assert all(w in lines[0] for w in words), lines[0]


def test_sweep_runs_with_table_plot_and_resume(tmp_path: Path) -> None:
    spec = tmp_path / "s.toml"
    spec.write_text('[axes]\nsize_mm = [16, 30, 44]\nmaterial = ["rigid", "ecoflex-00-30"]\n'
                    "[settings]\nhold_s = 0.3\n")
    out, png = tmp_path / "s.parquet", tmp_path / "map.png"
    r = run("sweep", "--spec", str(spec), "--workers", "2", "--out", str(out), "--plot",
            str(png), "--json")
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert res["trials"] == 6 and res["swept"] == ["size_mm", "material"]
    assert [row["outcome"] for row in res["rows"]] == ["too_small", "too_small", "grasped",
                                                       "grasped", "too_large", "too_large"]
    assert "hold kPa" in r.stderr and "6 trials on 2 worker(s)" in r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import pyarrow.parquet as pq

    assert pq.read_table(out).to_pylist() == res["rows"]
    again = run("sweep", "--spec", str(spec), "--workers", "2", "--out", str(out), "--resume",
                "--json")
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["resumed"] == 6
    assert json.loads(again.stdout)["rows"] == res["rows"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.png", "s.parquet", "s.toml"]


def test_load_spec_reads_the_example(tmp_path: Path) -> None:
    spec = load_spec(ROOT / "examples" / "sweep.toml")
    assert len(spec.trials()) >= 1 and spec.swept()
