"""The wind package's names load their modules on first use, and are those modules' own."""

from __future__ import annotations

import importlib

import pytest

import seesaw_ros.wind as wind

from ..fresh import run_fresh


def test_every_exported_name_is_its_modules_object() -> None:
    for name in wind.__all__:
        module = importlib.import_module(f"seesaw_ros.wind.{wind._MODULES[name]}")
        assert getattr(wind, name) is getattr(module, name), name
    assert set(wind._MODULES) == set(wind.__all__)


def test_the_simulator_loads_no_profile_and_no_scipy_stats() -> None:
    check = ("import sys; import seesaw_ros.model.simulator; "
             "print(sorted(m for m in ('scipy.stats', 'seesaw_ros.wind.profiles', "
             "'seesaw_ros.wind.commands') if m in sys.modules))")
    assert run_fresh(check) == "[]"


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="NoSuchName"):
        wind.NoSuchName  # noqa: B018 - the access is the test


def test_each_module_imports_first_and_the_profile_types_read_in_order() -> None:
    """Every module of the package imported on its own, in a fresh registry each time (the
    package once imported them all in a fixed order, which hid an import cycle)."""
    check = """
import importlib, pkgutil, sys
import seesaw_ros.wind
names = [i.name for i in pkgutil.iter_modules(seesaw_ros.wind.__path__, "seesaw_ros.wind.")]
orders = set()
for name in names:
    for m in [m for m in sys.modules if m.startswith("seesaw_ros.wind")]:
        del sys.modules[m]
    importlib.import_module(name)
    profiles = importlib.import_module("seesaw_ros.wind.profiles")
    orders.add(tuple(profiles.PROFILE_TYPES))
print(len(names), orders)
"""
    out = run_fresh(check)
    count, orders = out.split(" ", 1)
    assert int(count) >= 10 and orders.count("(") == 1, out
