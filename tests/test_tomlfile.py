"""tomlfile: every way a TOML input can be wrong is one line naming the flag and file."""

from __future__ import annotations

from pathlib import Path

import pytest

from bistable_gripper.exceptions import ConfigError, InvalidNameError
from bistable_gripper.tomlfile import check_table, read_toml


def test_a_good_file_reads_as_its_table(tmp_path: Path) -> None:
    p = tmp_path / "a.toml"
    p.write_text('samples = 3\n[params]\nBEAM_THICKNESS = [0.0015, 0.002]\n')
    assert read_toml(p, "--spec") == {"samples": 3, "params": {"BEAM_THICKNESS": [0.0015, 0.002]}}


@pytest.mark.parametrize(("name", "text", "says"), [
    ("a.json", "x = 1", "must end in .toml"),
    ("missing.toml", None, "no such file"),
    ("bad.toml", "x = = 1", "not valid TOML"),
    ("latin.toml", b"x = '\xe9'", "cannot read it"),
])
def test_a_bad_file_is_one_line(tmp_path: Path, name: str, text: str | bytes | None,
                                says: str) -> None:
    p = tmp_path / name
    if isinstance(text, str):
        p.write_text(text)
    elif isinstance(text, bytes):
        p.write_bytes(text)
    with pytest.raises(ConfigError) as exc:
        read_toml(p, "--objects")
    msg = str(exc.value)
    assert msg.startswith(f"--objects {str(p)!r}") and says in msg and "\n" not in msg


def test_check_table_names_the_bad_key_and_the_valid_ones() -> None:
    entry = {"name": "tube", "want": "grasp"}
    assert check_table("object 1", entry, ("name", "want", "mass_g")) is entry
    with pytest.raises(InvalidNameError) as exc:
        check_table("object 2", {"name": "x", "wnat": "grasp"}, ("name", "want"))
    assert str(exc.value) == "unknown key in object 2 'wnat'; valid choices: name, want"
    with pytest.raises(ConfigError) as cexc:
        check_table("object 3", ["name"], ("name",), "a table ([[object]])")
    assert str(cexc.value) == "object 3 must be a table ([[object]])"
