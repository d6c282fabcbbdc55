"""``seesaw-rig``: the rig's command line. Each sub-command lives in its own module."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from seesaw_ros import __version__
from seesaw_ros.errors import SeesawError

#: Sub-command modules; each defines ``register(subparsers)`` and sets ``func`` on its parser.
COMMANDS = ("simulate", "theory", "rig", "bag", "experiment", "demo", "figures", "compare")


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser."""
    parser = argparse.ArgumentParser(
        prog="seesaw-rig",
        description="Virtual wind-tunnel rig for a galloping seesaw oscillator with a tuned "
                    "absorber (Lumbantobing 2003).")
    parser.add_argument("--version", action="version", version=f"seesaw_ros {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"seesaw_ros.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"seesaw_ros.cli.{name}":
                raise
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the process exit code (2 for a usage or input error)."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except SeesawError as exc:
        print(f"seesaw-rig {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
