"""Reading a TOML input file (sweep specs, design problems) and checking a table's keys
(those and object sets), with one-line errors."""

from __future__ import annotations

import os
from collections.abc import Collection
from pathlib import Path
from typing import Any

from bistable_gripper.exceptions import ConfigError, InvalidNameError

__all__ = ["check_table", "read_toml"]


def check_table(where: str, entry: Any, keys: Collection[str],
                form: str = "a table") -> dict[str, Any]:
    """``entry``, checked to be a table whose every key is one of ``keys``.

    Args:
        where: What the entry is, for the message (``"object 2 in 'a.toml'"``).
        entry: The parsed value.
        keys: The valid keys.
        form: What it must be, for the message when it is not a table.

    Raises:
        ConfigError: ``entry`` is not a table: one line, ``{where} must be {form}``.
        InvalidNameError: A key not in ``keys``; the message lists the valid ones.
    """
    if not isinstance(entry, dict):
        raise ConfigError(f"{where} must be {form}")
    for key in entry:
        if key not in keys:
            raise InvalidNameError(f"key in {where}", key, keys)
    return entry


def read_toml(path: str | os.PathLike[str], flag: str) -> dict[str, Any]:
    """The parsed table of a ``.toml`` file given as ``flag`` on the command line.

    Raises:
        ConfigError: A wrong suffix, a missing or unreadable file, or invalid TOML; one
            line naming ``flag`` and the file.
    """
    try:
        import tomllib
    except ImportError:  # pragma: no cover - Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]

    p = Path(path)
    if p.suffix.lower() != ".toml":
        raise ConfigError(f"{flag} {str(path)!r} must end in .toml")
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{flag} {str(path)!r}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{flag} {str(path)!r}: cannot read it ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{flag} {str(path)!r}: not valid TOML ({exc})") from None
