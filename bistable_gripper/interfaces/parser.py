"""The command line's argument parser: a usage error is one line and exit code 2."""

from __future__ import annotations

import argparse
import os
import sys
from typing import TYPE_CHECKING, NoReturn

if TYPE_CHECKING:
    from bistable_gripper.params import GripperParams

__all__ = ["Parser", "model_from_args", "params_flags", "tool_main"]


def params_flags(p: argparse.ArgumentParser, *, sets: bool = True) -> None:
    """``--params NAME|FILE.toml`` and repeatable ``--set NAME=VALUE`` (the run's model).

    Without either, ``BISTABLE_GRIPPER_PARAMS`` is the default (`model_from_args`, and
    `bistable_gripper.interfaces.cli.main` for the subcommands).
    """
    p.add_argument("--params", metavar="NAME|FILE.toml",
                   help="the model's constants: a calibration (default, strict) or a TOML "
                        "file's [params] table (default: the default model; see `params`)")
    if sets:
        p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                       help="change a constant of the model (NAME=VALUE or NAME*=FACTOR, "
                            "comma-separated, repeatable; names: `params`)")


def model_from_args(args: argparse.Namespace) -> GripperParams:
    """The model a tool's ``--params`` and ``--set`` name, else ``BISTABLE_GRIPPER_PARAMS``
    (ConfigError on a bad one)."""
    from bistable_gripper.params import from_cli

    return from_cli(args.params, getattr(args, "set", []) or [], os.environ)


def tool_main(name: str) -> NoReturn:
    """``python -m bistable_gripper.tools.X``: the same as ``bistable-gripper NAME`` (its
    one-line errors and exit codes)."""
    from bistable_gripper.interfaces.cli import main

    sys.exit(main([name, *sys.argv[1:]]))


class Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")
