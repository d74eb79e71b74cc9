"""Reading a TOML input file with one-line errors (sweep specs, design problems)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from bistable_gripper.exceptions import ConfigError

__all__ = ["read_toml"]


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
