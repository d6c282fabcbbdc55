"""Pinned gust values: the series and the gusty runs must not change when the code does.

The values were taken from the implementation before its speed-up (splitmix64 normals,
Box-Muller, the von Karman sections run over a precomputed block, then the RK4 kernel);
any rewrite must give them bit for bit, for every seed, model, block cut and schedule,
and the smooth runs too. Floats are compared
through ``float.hex`` and a SHA-256 of the raw bytes, so nothing is rounded away.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from seesaw_ros.model.gust import unit_series
from seesaw_ros.model.parameters import preset
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.profiles import profile_from_dict
from seesaw_ros.wind.turbulence import Buffeting, Turbulence

HALF = 1.0 / 32.0

#: spec -> (xi at 0, 1, 2, 4096; b at 1, 4096; SHA-256 prefix of xi and b bytes).
SERIES = [
    (Turbulence(0.05, 1, time_scale=10.0),
     ("-0x1.4f23b459f093bp-4", "-0x1.5086f565834d9p-4", "-0x1.406a7f979ae4cp-2",
      "0x1.d91ce8cde2b9dp-1"), ("0x0.0p+0", "0x0.0p+0"), "b9a1a8cd0530725a"),
    (Turbulence(0.05, 12345, time_scale=3.0, buffeting=Buffeting(0.1, 5.0)),
     ("0x1.bcd302e59f7c7p-1", "0x1.4c4631f68afbep+0", "0x1.0c9d6579043fep+0",
      "0x1.9f1c939d4b1fep-3"), ("0x1.0bda03529b199p-1", "-0x1.52fd89dae05bap-2"),
     "369adbc4fb86006a"),
    (Turbulence(0.05, 3, model="white", buffeting=Buffeting(0.1, 5.0)),
     ("-0x1.e14b5172b51fcp-2", "0x1.76b4ce8dabf28p-1", "-0x1.d82c164310688p-2",
      "-0x1.0eb4c6e707ea0p+1"), ("0x1.1ae3f2f8e37adp+1", "-0x1.950e09f76c63ep-1"),
     "915405b7f1fe7813"),
    (Turbulence(0.05, 2, time_scale=0.05),
     ("0x1.b2c4029c43993p-3", "-0x1.13d30e141d05fp-1", "-0x1.e451e35c7599cp-2",
      "0x1.523438437e67dp-1"), ("0x0.0p+0", "0x0.0p+0"), "db7dbc7868dbd54c"),
]


def _digest(*arrays: np.ndarray) -> str:
    return hashlib.sha256(b"".join(a.tobytes() for a in arrays)).hexdigest()[:16]


@pytest.mark.parametrize(("spec", "xi_hex", "b_hex", "digest"), SERIES,
                         ids=["vk", "vk-buffeting", "white-buffeting", "vk-short-scale"])
def test_unit_series_is_pinned(spec: Turbulence, xi_hex: tuple, b_hex: tuple,
                               digest: str) -> None:
    """4097 half-steps of each spec: the same values, to the last bit, as before."""
    xi, b = unit_series(spec, 4097, half_step=HALF)
    assert tuple(float(xi[i]).hex() for i in (0, 1, 2, 4096)) == xi_hex
    assert tuple(float(b[i]).hex() for i in (1, 4096)) == b_hex
    assert _digest(xi, b) == digest


def _staircase(*chunks: int) -> np.ndarray:
    prof = profile_from_dict({"type": "staircase", "levels": [4.5, 5.5], "dwell": 400,
                              "turbulence": {"intensity": 0.05, "time_scale": 5.0, "seed": 7,
                                             "buffeting": {"intensity": 0.05}}})
    sim = Simulator(preset("paper-q1022"), schedule=prof.schedule(0.0, 0.0),
                    initial=np.zeros(4))
    return np.vstack([sim.advance(n).samples for n in chunks])


SWEEP = {"type": "sweep", "u_lo": 3.0, "u_hi": 4.0, "step": 0.5, "dwell": 300, "kick": 0.001}


def _sweep(*chunks: int, variant: str = "full", turbulence: bool = True) -> np.ndarray:
    """Kicks, T_L = L / U changing at every plateau, and buffeting with its own bandwidth."""
    prof = profile_from_dict({**SWEEP, **({"turbulence": {
        "intensity": 0.05, "length_scale": 40.0, "seed": 99,
        "buffeting": {"intensity": 0.02, "bandwidth": 3.0}}} if turbulence else {})})
    sim = Simulator(preset("paper-q1022"), variant=variant, schedule=prof.schedule(0.0, 0.0))
    return np.vstack([sim.advance(n).samples for n in chunks])


def _smooth(*chunks: int) -> np.ndarray:
    return _sweep(*chunks, turbulence=False)


def _smooth_no_absorber(*chunks: int) -> np.ndarray:
    return _sweep(*chunks, variant="no_absorber", turbulence=False)


@pytest.mark.parametrize(("run", "chunks", "rows_at", "psi_hex", "digest"), [
    (_staircase, ((6400,), (1, 999, 3000, 2400)), (100, 3199, 6399),
     ("0x1.4fffab89170b1p-14", "0x1.891c51da32a30p-11", "0x1.1cb7160f3d5f0p-8"),
     "5a34002d7152f640"),
    (_sweep, ((12000,), (5, 2000, 7, 9988)), (100, 6000, 11999),
     ("0x1.549c6627a385cp-14", "-0x1.6ebd779e18a7ap-11", "-0x1.df999bb967b1ep-12"),
     "c09451ef703de004"),
    (_smooth, ((5, 2000, 7, 9988),), (100, 6000, 11999),
     ("0x1.a767920614fb1p-14", "-0x1.f312fe37d2dc2p-11", "-0x1.dd121e37ad360p-13"),
     "c131972acccaa2e0"),
    (_smooth_no_absorber, ((5, 2000, 7, 9988),), (100, 6000, 11999),
     ("0x1.ab0422bdc8ceep-14", "-0x1.5c4b1989168c6p-9", "-0x1.462c53ab5eba3p-5"),
     "e58bbd451236608c"),
], ids=["staircase", "sweep-length-scale", "smooth", "smooth-no-absorber"])
def test_gusty_simulator_runs_are_pinned(run, chunks: tuple, rows_at: tuple, psi_hex: tuple,
                                         digest: str) -> None:
    """Whole runs (every column of every sample), in one advance and in odd chunks; the
    smooth runs pin the integrator's path without gusts."""
    for cut in chunks:
        rows = run(*cut)
        assert tuple(float(rows[i, 1]).hex() for i in rows_at) == psi_hex
        assert _digest(rows) == digest
