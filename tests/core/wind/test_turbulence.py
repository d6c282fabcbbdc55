"""Turbulence spec: the fit to the von Karman shape, validation, round trips, gust segments."""

from __future__ import annotations

import json

import numpy as np
import pytest

from seesaw_ros.errors import ExperimentError, WindSpecError
from seesaw_ros.experiments.spec import spec_from_dict
from seesaw_ros.wind.commands import command_to_json, parse_command
from seesaw_ros.wind.profiles import Staircase, profile_from_dict
from seesaw_ros.wind.schedule import GustSegment, WindSchedule
from seesaw_ros.wind.turbulence import (
    TIME_SCALE_MAX,
    VK_CORNER,
    VK_POLES,
    VK_ZEROS,
    Turbulence,
    fit_psd,
    turbulence_from_dict,
)

TURB = {"intensity": 0.05, "time_scale": 10.0, "seed": 7}


def stair(**kw: object) -> dict:
    return {"type": "staircase", "levels": [4.0, 5.0, 6.0], "dwell": 100, "kick": 0.0, **kw}


def test_rational_fit_follows_the_von_karman_shape_over_seven_decades() -> None:
    """|H|^2 of the stored poles and zeros is within 0.15 % of (1 + (x/x_c)^2)^(-5/6)."""
    x = np.geomspace(1e-3, 1e4, 4000)
    target = (1.0 + (x / VK_CORNER) ** 2) ** (-5.0 / 6.0)
    assert np.max(np.abs(fit_psd(x) / target - 1.0)) < 1.5e-3
    # Poles and zeros interleave (a minimum-phase, stable, monotone-falling filter).
    assert all(p < z < q for p, z, q in zip(VK_POLES, VK_ZEROS, VK_POLES[1:]))


BAD = [
    ({"time_scale": 10.0, "seed": 1}, r"profile\.turbulence\.intensity is required"),
    ({"intensity": 0.05, "time_scale": 10.0}, r"profile\.turbulence\.seed is required"),
    ({**TURB, "intensity": 0.9},
     r"profile\.turbulence\.intensity must be >= 0 and <= 0\.5, got 0\.9"),
    ({**TURB, "intensity": "5%"}, r"profile\.turbulence\.intensity must be a finite number"),
    ({**TURB, "seed": -1}, r"profile\.turbulence\.seed must be an integer 0 \.\. 2\*\*63 - 1"),
    ({**TURB, "seed": True}, r"profile\.turbulence\.seed must be an integer"),
    ({**TURB, "seed": 1.5}, r"profile\.turbulence\.seed must be an integer"),
    ({**TURB, "model": "kaimal"},
     r"profile\.turbulence\.model must be one of von_karman, white, got 'kaimal'"),
    ({**TURB, "length_scale": 50.0}, r"profile\.turbulence needs exactly one of time_scale"),
    ({"intensity": 0.05, "seed": 1}, r"profile\.turbulence needs exactly one of time_scale"),
    ({**TURB, "model": "white"},
     r"profile\.turbulence\.time_scale does not apply to model 'white'"),
    ({**TURB, "time_scale": 0.0}, r"profile\.turbulence\.time_scale must be >= 0\.01"),
    ({**TURB, "time_scale": 1e9},
     r"profile\.turbulence\.time_scale must be >= 0\.01 and <= 10000"),
    ({**TURB, "scale": 1}, r"profile\.turbulence\.scale is not a key of turbulence \(allowed: "),
    ({**TURB, "buffeting": 0.1}, r"profile\.turbulence\.buffeting must be a mapping"),
    ({**TURB, "buffeting": {"bandwidth": 2}},
     r"profile\.turbulence\.buffeting\.intensity is required"),
    ({**TURB, "buffeting": {"intensity": 0.1, "bandwidth": 0}},
     r"profile\.turbulence\.buffeting\.bandwidth must be > 0"),
    ({**TURB, "buffeting": {"intensity": 0.1, "band": 2}},
     r"profile\.turbulence\.buffeting\.band is not a key of buffeting"),
    ([0.05], r"profile\.turbulence must be a mapping with intensity, seed"),
]


@pytest.mark.parametrize(("turb", "match"), BAD, ids=[m for _, m in BAD])
def test_bad_turbulence_is_named_with_its_key_path(turb: object, match: str) -> None:
    """Every bad turbulence value is a WindSpecError naming the key path and the value."""
    with pytest.raises(WindSpecError, match=match):
        profile_from_dict(stair(turbulence=turb))


def test_a_command_names_the_whole_path() -> None:
    """Inside a wind command the path starts at the command."""
    text = json.dumps({"action": "start", "profile": stair(turbulence={**TURB, "seed": -3})})
    with pytest.raises(WindSpecError, match=r"^wind command: profile\.turbulence\.seed must"):
        parse_command(text)


@pytest.mark.parametrize("turb", [
    TURB,
    {"intensity": 0.1, "length_scale": 40.0, "seed": 2**63 - 1,
     "buffeting": {"intensity": 0.2, "bandwidth": 3.0}},
    {"intensity": 0.0, "seed": 0, "model": "white", "buffeting": {"intensity": 0.1}},
])
def test_profiles_and_commands_round_trip_with_turbulence(turb: dict) -> None:
    """to_dict / from_dict and command JSON keep the turbulence exactly."""
    for profile in (stair(turbulence=turb),
                    {"type": "constant", "u": 3.0, "turbulence": turb},
                    {"type": "ramp", "u1": 3.0, "duration": 50.0, "turbulence": turb},
                    {"type": "csv", "rows": [[0, 1.0], [10, 2.0]], "turbulence": turb}):
        p = profile_from_dict(profile)
        assert profile_from_dict(p.to_dict()) == p
        assert p.turbulence == turbulence_from_dict(turb)
        cmd = parse_command(json.dumps({"action": "start", "profile": profile}))
        assert parse_command(command_to_json(cmd)) == cmd
        assert "turbulence I_u=" in p.summary()


def test_time_scale_gives_one_segment_from_the_experiment_start() -> None:
    """One gust segment at t0 whose origin is t0; its spec and T_L survive the JSON form."""
    s = profile_from_dict(stair(turbulence=TURB)).schedule(100.0, 0.0)
    assert s.gusts == (GustSegment(100.0, Turbulence(0.05, 7, time_scale=10.0), 100.0, 10.0),)
    assert WindSchedule.from_dict(json.loads(json.dumps(s.to_dict()))) == s


def test_length_scale_converts_with_each_plateaus_wind() -> None:
    """T_L = L / U of each plateau (Taylor), from the plateau start; the lead-in takes the first."""
    s = profile_from_dict(stair(turbulence={"intensity": 0.05, "length_scale": 60.0, "seed": 1},
                                ramp_in=20.0, transition=10.0)).schedule(0.0, 0.0)
    assert [(g.t, g.origin, g.time_scale) for g in s.gusts] == [
        (0.0, 0.0, 15.0), (130.0, 0.0, 12.0), (240.0, 0.0, 10.0)]
    # Zero wind would make T_L infinite: it is clamped.
    assert Turbulence(0.05, 1, length_scale=60.0).scale_at(0.0) == TIME_SCALE_MAX


def test_a_later_smooth_command_turns_the_gusts_off_where_it_starts() -> None:
    """Splicing a smooth schedule adds a smooth segment; the earlier gusts are kept."""
    gusty = profile_from_dict(stair(turbulence=TURB)).schedule(0.0, 0.0)
    smooth = profile_from_dict(stair()).schedule(150.0, 5.0)
    cut = gusty.splice(smooth, 150.0)
    assert [(g.t, g.spec is None) for g in cut.gusts] == [(0.0, False), (150.0, True)]
    assert smooth.splice(smooth, 150.0).gusts == ()


def test_a_settled_level_keeps_the_experiments_gust_series() -> None:
    """After a level settles, the rest of the experiment counts its gusts from the same origin."""
    prof = Staircase((4.0, 5.0), 2000.0, settle={"tol": 1e-5}, turbulence=TURB)
    s = prof.schedule(10.0, 0.0)
    ended = s.end_plateau(0, 1500.0, prof.rest(0, 1500.0))
    assert {g.origin for g in ended.gusts} == {10.0}
    assert ended.gusts[0] == s.gusts[0]


def test_an_experiment_may_rely_on_turbulence_instead_of_a_kick(tmp_path) -> None:
    """kick 0 is refused in smooth wind and accepted with turbulence."""
    data = {"description": "gusts", "model": {"preset": "paper"},
            "wind": {"profile": stair()}}
    with pytest.raises(ExperimentError, match=r"kick must be non-zero.*turbulence"):
        spec_from_dict(data, name="x", source=tmp_path / "x.yaml")
    data["wind"]["profile"] = stair(turbulence=TURB)
    spec = spec_from_dict(data, name="x", source=tmp_path / "x.yaml")
    assert spec.command()["profile"]["turbulence"] == Turbulence(**TURB).to_dict()


def test_the_wind_cli_option_takes_key_values_or_json_and_checks_them() -> None:
    """``seesaw-rig wind --turbulence`` builds the profile key; bad values fail as argparse
    types."""
    import argparse

    from seesaw_ros.cli.options import turbulence_option
    from seesaw_ros.cli.rig import wind_command

    spec = turbulence_option("intensity=0.05,time_scale=10,seed=7,buffeting.intensity=0.1")
    assert spec == {**TURB, "model": "von_karman",
                    "buffeting": {"intensity": 0.1, "bandwidth": 10.0}}
    assert turbulence_option(json.dumps(TURB)) == Turbulence(**TURB).to_dict()
    args = argparse.Namespace(profile="constant", u=4.0, kick=0.0, name="", turbulence=spec)
    parse_command(json.dumps(wind_command(args)))
    for bad, match in (("intensity=0.05,seed=7", "needs exactly one of time_scale"),
                       ("intensity=2,time_scale=10,seed=7", r"turbulence\.intensity must be"),
                       ("intensity", "is not key=value"), ("{bad", "not a JSON object")):
        with pytest.raises(argparse.ArgumentTypeError, match=match):
            turbulence_option(bad)
