"""A command line that names a sub-command imports only that sub-command's module."""

from __future__ import annotations

import argparse
import importlib

import pytest

from seesaw_ros.cli import COMMAND_MODULES, COMMANDS, build_parser

from ..fresh import run_fresh


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_the_table_names_every_sub_command_with_the_module_that_registers_it() -> None:
    registered = {}
    for name in COMMANDS:
        sub = argparse.ArgumentParser().add_subparsers()
        importlib.import_module(f"seesaw_ros.cli.{name}").register(sub)
        registered.update(dict.fromkeys(sub.choices, name))
    assert registered == COMMAND_MODULES


@pytest.mark.parametrize("command", sorted(COMMAND_MODULES))
def test_a_sub_command_parses_as_with_the_full_parser(command: str) -> None:
    lazy = _subparsers(build_parser([command, "--help"]))
    assert set(lazy) == {c for c, m in COMMAND_MODULES.items() if m == COMMAND_MODULES[command]}
    assert lazy[command].format_help() == _subparsers(build_parser())[command].format_help()


@pytest.mark.parametrize("argv", [[], ["--help"], ["-h", "up"], ["--he"], ["nonsense", "up"]])
def test_help_no_command_and_an_unknown_one_get_every_sub_command(argv: list[str]) -> None:
    assert set(_subparsers(build_parser(argv))) == set(COMMAND_MODULES)


def test_status_imports_no_other_sub_command_module() -> None:
    check = ("import sys; from seesaw_ros.cli import COMMANDS, build_parser; "
             "build_parser(['status', '--namespace', '/x']); "
             "print(sorted(m for m in COMMANDS if f'seesaw_ros.cli.{m}' in sys.modules))")
    assert run_fresh(check) == str(["discovery", "rig"])  # rig uses discovery's options
