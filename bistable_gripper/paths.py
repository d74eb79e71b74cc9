"""Output paths: checked before any work, written atomically."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["writable"]


def writable(folder: Path) -> bool:
    """Whether a file can be created in ``folder``.

    os.access alone says yes to root almost anywhere (and /proc takes no new file even
    from root), so a temporary file is made and removed.
    """
    if not os.access(folder, os.W_OK):
        return False
    try:
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False
