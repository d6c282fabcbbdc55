"""``seesaw-rig``: the rig's command line. Each sub-command lives in its own module."""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

from seesaw_ros import __version__
from seesaw_ros.errors import SeesawError

#: Sub-command modules; each defines ``register(subparsers)`` and sets ``func`` on its parser.
COMMANDS = ("simulate", "theory", "rig", "watch", "bag", "experiment", "demo", "figures",
            "compare", "discovery", "study")
#: The module that registers each sub-command (and alias): a command line that names one
#: imports only that module (the others' imports took 1.6 s here, 8-16 s under load).
COMMAND_MODULES = {
    "simulate": "simulate", "theory": "theory", "up": "rig", "wind": "rig", "status": "rig",
    "watch": "watch", "record": "bag", "replay": "bag", "play": "bag", "bag": "bag",
    "experiment": "experiment", "demo": "demo", "figures": "figures", "compare": "compare",
    "discovery-server": "discovery", "study": "study",
}


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (exit 2), pointing to ``--help``.

    Sub-command parsers inherit the class, so this holds for every sub-command.
    """

    def error(self, message: str) -> NoReturn:
        """Print ``PROG: error: MESSAGE (see PROG --help)`` and exit with code 2."""
        text = " ".join(message.split())
        self.exit(2, f"{self.prog}: error: {text} (see {self.prog} --help)\n")


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser: every sub-command's, or with ``argv`` naming one, only the
    sub-commands of its module (``--help``, no command or an unknown one: all of them)."""
    parser = OneLineParser(
        prog="seesaw-rig",
        description="Virtual wind-tunnel rig for a galloping seesaw oscillator with a tuned "
                    "absorber (Lumbantobing 2003).")
    parser.add_argument("--version", action="version", version=f"seesaw_ros {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    chosen = None
    for word in argv or ():
        if not word.startswith("-"):
            chosen = COMMAND_MODULES.get(word)
            break
        if word == "-h" or (len(word) > 2 and "--help".startswith(word)):
            break  # the top-level help lists every sub-command
    for name in COMMANDS if chosen is None else (chosen,):
        try:
            module = importlib.import_module(f"seesaw_ros.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"seesaw_ros.cli.{name}":
                raise
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the process exit code (2 for a usage or input error).

    Every failure is one line on stderr: a usage error, a :class:`SeesawError`, an
    :class:`OSError` (a path that cannot be written, a full disk) naming its file. A closed
    stdout (``seesaw-rig bag info BAG | head -1``) ends the command quietly.
    """
    try:
        words = list(sys.argv[1:] if argv is None else argv)
        args = build_parser(words).parse_args(words)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else 2
    except BrokenPipeError:  # --help into a closed pipe
        _quiet_stdout()
        return 0
    name = " ".join(filter(None, (args.command, getattr(args, "bag_command", None))))
    try:
        return int(args.func(args) or 0)
    except SeesawError as exc:
        _error(name, " ".join(str(exc).split()))
        return 2
    except BrokenPipeError:
        _quiet_stdout()
        return 0
    except OSError as exc:
        where = f" {exc.filename!r}" if exc.filename else ""
        _error(name, f"cannot use{where}: {exc.strerror or exc}")
        return 2
    except MemoryError:
        _error(name, "out of memory; ask for a shorter run or fewer samples")
        return 2
    except KeyboardInterrupt:
        return 130


def _error(command: str, text: str) -> None:
    try:
        print(f"seesaw-rig {command}: error: {text}", file=sys.stderr, flush=True)
    except OSError:
        pass


def _quiet_stdout() -> None:
    """After EPIPE on stdout: point it at /dev/null so the exit-time flush cannot fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    raise SystemExit(main())
