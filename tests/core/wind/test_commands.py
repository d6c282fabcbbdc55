"""Wind commands: JSON parsing, every rejection reason, round trip, replace and stop."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.commands import (
    MAX_COMMAND_CHARS,
    MAX_NAME_CHARS,
    WindCommand,
    command_from_dict,
    command_schedule,
    command_to_json,
    describe,
    parse_command,
)
from seesaw_ros.wind.profiles import MAX_LEVELS, Constant, Staircase, Sweep

EXAMPLE = ('{"action": "start", "name": "sweep-1", "profile": {"type": "staircase", '
           '"levels": [0.5, 0.6], "dwell": 2000, "kick": 0.01}}')


def start(profile: dict, **top: object) -> str:
    return json.dumps({"action": "start", "profile": profile, **top})


def stair(**kw: object) -> dict:
    return {"type": "staircase", "levels": [1.0, 2.0], "dwell": 100, **kw}


def sweep(**kw: object) -> dict:
    return {"type": "sweep", "u_lo": 3, "u_hi": 10, "step": 0.25, "dwell": 2000, **kw}


def test_example_command() -> None:
    """The brief's example parses into a named staircase start that replaces."""
    cmd = parse_command(EXAMPLE)
    assert cmd.action == "start" and cmd.name == "sweep-1" and cmd.replace
    assert cmd.profile == Staircase((0.5, 0.6), 2000.0, kick=0.01)
    s = command_schedule(cmd, t0=500.0, u_now=0.0)
    assert s.at(500.0) == 0.5 and s.at(2500.0) == 0.6
    assert [k.t for k in s.kicks] == [500.0, 2500.0]


def test_staircase_range_form_and_paper_sweep() -> None:
    """u_start/u_stop/step builds the exact grid; the paper's sweep has 57 levels."""
    cmd = parse_command(start({"type": "staircase", "u_start": 0.5, "u_stop": 2.0,
                               "step": 0.1, "dwell": 2000, "kick": 0.01}))
    assert cmd.profile.levels == tuple((5 + i) / 10 for i in range(16))  # type: ignore[union-attr]
    sw = parse_command(start(sweep(kick=0.01))).profile
    assert isinstance(sw, Sweep) and len(sw.levels) == 57 and sw.duration == 114000.0


BAD = [
    # JSON itself
    ("{", r"wind command is not valid JSON: Expecting"),
    ("", r"wind command is not valid JSON"),
    ("[1, 2]", r"wind command must be a JSON object, got array"),
    ('"start"', r"wind command must be a JSON object, got str"),
    ("null", r"wind command must be a JSON object, got NoneType"),
    ('{"action": "stop", "action": "start"}', r"duplicate key 'action'"),
    ('{"action": "start", "profile": {"type": "constant", "u": 1, "u": 2}}',
     r"duplicate key 'u'"),
    ("[" * 100000 + "]" * 100000, r"not valid JSON"),
    # non-finite numbers (Python's json accepts these tokens)
    (start({"type": "constant", "u": 1, "kick": "K"}).replace('"K"', "NaN"),
     r"profile\.kick must be a finite number, got NaN"),
    (start({"type": "constant", "u": "K"}).replace('"K"', "Infinity"),
     r"profile\.u must be a finite number, got Infinity"),
    (start(stair(levels=[1.0, "K"])).replace('"K"', "-Infinity"),
     r"profile\.levels\[1\] must be a finite number, got -Infinity"),
    (start({"type": "constant", "u": "K"}).replace('"K"', "1e400"),
     r"profile\.u must be a finite number, got 1e400"),
    (start({"type": "constant", "u": 10 ** 400}), r"profile\.u must be a finite number, got 1000"),
    ('{"action": "stop", "u": NaN}', r"wind command: u must be a finite number, got NaN"),
    # top-level keys
    ('{"profile": {}}', r"action is required"),
    ('{"action": "go"}', r"action must be one of 'start', 'stop', got 'go'"),
    ('{"action": 1}', r"action must be one of 'start', 'stop', got 1"),
    ('{"action": "start"}', r"profile is required for 'start'"),
    (start(stair(), profil=1), r"'profil' is not a key of a 'start' command \(allowed: "),
    ('{"action": "stop", "profile": {"type": "constant", "u": 1}}',
     r"'profile' is not a key of a 'stop' command"),
    ('{"action": "stop", "replace": false}', r"'replace' is not a key of a 'stop' command"),
    (start(stair(), u=1), r"'u' is not a key of a 'start' command"),
    (start(stair(), version=2), r"version must be 1, got 2"),
    (start(stair(), version=True), r"version must be 1, got True"),
    (start(stair(), name=7), r"name must be a string, got 7"),
    (start(stair(), name="a" * (MAX_NAME_CHARS + 1)),
     rf"name is {MAX_NAME_CHARS + 1} characters, more than MAX_NAME_CHARS"),
    (start(stair(), name="two\nlines"), r"name must not hold control characters"),
    (start(stair(), replace="yes"), r"replace must be true or false, got 'yes'"),
    # profile keys and types
    (start([1]), r"profile must be an object, got \[1\]"),
    (start({"u": 1}), r"profile\.type is required \(one of constant, step, ramp, "),
    (start({"type": "stairs"}), r"profile\.type must be one of constant, .*got 'stairs'"),
    (start(stair(dwel=1)), r"profile\.dwel is not a key of a 'staircase' profile \(allowed: "),
    (start(sweep(levels=[1])), r"profile\.levels is not a key of a 'sweep' profile"),
    (start({"type": "ramp", "u1": 1, "duration": 10, "ramp_in": 5}),
     r"profile\.ramp_in is not a key of a 'ramp' profile"),
    (start({"type": "staircase", "levels": [1]}), r"profile\.dwell is required for a 'staircase'"),
    (start({"type": "sweep", "u_lo": 1, "u_hi": 2, "dwell": 1}),
     r"profile\.step is required for a 'sweep' profile"),
    (start({"type": "step", "u1": 1}), r"profile\.t_step is required for a 'step' profile"),
    (start({"type": "constant"}), r"profile\.u is required for a 'constant' profile"),
    (start(stair(dwell="2000")), r"profile\.dwell must be a finite number, got '2000'"),
    (start(stair(kick=True)), r"profile\.kick must be a finite number, got True"),
    (start(stair(levels=1.0)), r"profile\.levels must be a list, got 1\.0"),
    (start(stair(levels="1,2")), r"profile\.levels must be a list, got '1,2'"),
    (start(stair(levels=[[1.0]])), r"profile\.levels\[0\] must be a finite number, got \[1\.0\]"),
    (start(stair(levels=[])), r"profile\.levels must hold at least one level"),
    (start(stair(u_start=1)), r"profile\.u_start cannot be combined with levels"),
    (start({"type": "staircase", "u_start": 1, "u_stop": 2, "dwell": 1}),
     r"profile\.step is required for a 'staircase' profile without levels"),
    (start({"type": "staircase", "dwell": 1}),
     r"profile\.u_start is required for a 'staircase' profile without levels"),
    # values
    (start({"type": "constant", "u": -0.5}),
     r"profile\.u must be >= 0 \(wind cannot be negative\), got -0\.5"),
    (start({"type": "constant", "u": 50.5}), r"profile\.u must be <= U_MAX = 50, got 50\.5"),
    (start(stair(levels=[1, 60])), r"profile\.levels\[1\] must be <= U_MAX = 50, got 60\.0"),
    (start({"type": "step", "u0": -1, "u1": 1, "t_step": 1}), r"profile\.u0 must be >= 0"),
    (start(stair(dwell=0)), r"profile\.dwell must be > 0 tau, got 0\.0"),
    (start(stair(dwell=-5)), r"profile\.dwell must be > 0 tau, got -5\.0"),
    (start(stair(dwell=1e-6)), r"profile\.dwell must be >= MIN_INTERVAL = 0\.001 tau"),
    (start(stair(dwell=2e7)), r"profile\.dwell must be <= MAX_DURATION = 1e\+07 tau"),
    (start({"type": "ramp", "u1": 1, "duration": 0}), r"profile\.duration must be > 0 tau"),
    (start({"type": "ramp", "u1": 1, "duration": 1e8}), r"profile\.duration must be <= MAX_DUR"),
    (start({"type": "step", "u1": 1, "t_step": -1}), r"profile\.t_step must be > 0 tau"),
    (start(stair(transition=-1)), r"profile\.transition must be >= 0 tau, got -1\.0"),
    (start(stair(ramp_in=-1)), r"profile\.ramp_in must be >= 0 tau, got -1\.0"),
    (start(stair(kick=2.0)), r"profile\.kick must satisfy \|kick\| <= KICK_MAX = 1, got 2\.0"),
    (start(stair(levels=[1.0] * 2000, dwell=10000)),
     r"profile: total duration 2e\+07 tau exceeds MAX_DURATION = 1e\+07 tau"),
    (start(stair(levels=[1.0] * (MAX_LEVELS + 1))),
     r"profile\.levels has 10001 levels, more than MAX_LEVELS = 10000"),
    (start(sweep(step=0.3)),
     r"profile\.step = 0\.3 does not divide the range 3\.0\.\.10\.0 into whole steps"),
    (start(sweep(step=20)), r"profile\.step = 20\.0 does not divide the range"),
    (start(sweep(step=0)), r"profile\.step must be >= MIN_STEP = 1e-06, got 0\.0"),
    (start(sweep(step=-0.25)), r"profile\.step must be >= MIN_STEP"),
    (start(sweep(u_lo=0, u_hi=50, step=0.001)),
     r"profile\.step = 0\.001 makes 50001 levels from 0\.0 to 50\.0, more than MAX_LEVELS"),
    (start(sweep(u_hi=2)), r"profile\.u_hi must be > u_lo = 3\.0, got 2\.0"),
    (start({"type": "staircase", "u_start": 0.5, "u_stop": 2.0, "step": 0.4, "dwell": 1}),
     r"profile\.step = 0\.4 does not divide the range 0\.5\.\.2\.0"),
    # csv profiles
    (start({"type": "csv"}), r"profile of type 'csv' needs exactly one of path or rows"),
    (start({"type": "csv", "path": "a.csv", "rows": [[0, 1], [1, 1]]}),
     r"needs exactly one of path or rows"),
    (start({"type": "csv", "path": "a.csv", "source": "b"}),
     r"profile\.source is set from path; give it only with rows"),
    (start({"type": "csv", "path": ""}), r"profile\.path must be a non-empty string, got ''"),
    (start({"type": "csv", "path": 3}), r"profile\.path must be a non-empty string, got 3"),
    (start({"type": "csv", "path": "/nonexistent/w.csv"}),
     r"csv file '/nonexistent/w\.csv' cannot be read"),
    (start({"type": "csv", "rows": [[0, 1], [5, 2], [3, 1]]}),
     r"profile\.rows\[2\]\.t = 3\.0 is before the previous time 5\.0"),
    (start({"type": "csv", "rows": [[1, 1], [5, 2]]}), r"profile\.rows\[0\]\.t must be 0"),
    (start({"type": "csv", "rows": [[0, 1], [5, -2]]}), r"profile\.rows\[1\]\.U must be >= 0"),
    (start({"type": "csv", "rows": [[0, 1], [5]]}), r"profile\.rows\[1\] must be a \[t, U\] pair"),
    (start({"type": "csv", "rows": {"0": 1}}), r"profile\.rows must be a list"),
    # stop
    ('{"action": "stop", "u": -1}', r"wind command: u must be >= 0 \(wind cannot be negative\)"),
    ('{"action": "stop", "u": 100}', r"wind command: u must be <= U_MAX = 50"),
    ('{"action": "stop", "u": "0"}', r"wind command: u must be a finite number, got '0'"),
    ('{"action": "stop", "ramp_in": 10}', r"ramp_in = 10\.0 needs u \(the wind to ramp to\)"),
    ('{"action": "stop", "u": 1, "ramp_in": -1}', r"wind command: ramp_in must be >= 0 tau"),
]


@pytest.mark.parametrize(("text", "match"), BAD, ids=[m for _, m in BAD])
def test_rejection(text: str, match: str) -> None:
    """Each malformed command is a WindSpecError whose message names the key and value."""
    with pytest.raises(WindSpecError, match=match):
        parse_command(text)


def test_rejects_non_text_and_oversized_input() -> None:
    """Only str is parsed, and at most MAX_COMMAND_CHARS of it."""
    with pytest.raises(WindSpecError, match="must be JSON text, got bytes"):
        parse_command(b'{"action": "stop"}')
    pad = " " * MAX_COMMAND_CHARS
    with pytest.raises(WindSpecError, match=r"more than MAX_COMMAND_CHARS = 1000000"):
        parse_command('{"action": "stop"}' + pad)


def test_command_from_dict_rejects_yaml_style_nan() -> None:
    """A dict holding float('nan') (as YAML's .nan gives) is refused like the JSON token."""
    with pytest.raises(WindSpecError, match=r"profile\.dwell must be a finite number, got nan"):
        command_from_dict({"action": "start", "profile": stair(dwell=math.nan)})


def test_python_construction_is_validated() -> None:
    """WindCommand checks its own invariants, not only the parser."""
    with pytest.raises(WindSpecError, match=r"a 'start' needs a profile, got None"):
        WindCommand("start")
    with pytest.raises(WindSpecError, match=r"a 'stop' takes no profile"):
        WindCommand("stop", profile=Constant(1.0))
    with pytest.raises(WindSpecError, match=r"u and ramp_in belong to 'stop'"):
        WindCommand("start", profile=Constant(1.0), u=1.0)
    with pytest.raises(WindSpecError, match=r"replace belongs to 'start'"):
        WindCommand("stop", replace=False)


ROUND_TRIP = [
    EXAMPLE,
    '{"action": "stop"}',
    '{"action": "stop", "name": "x", "u": 0}',
    '{"action": "stop", "u": 1.5, "ramp_in": 200}',
    start(sweep(kick=0.01, transition=25, ramp_in=100), name="Q=1.022 sweep", replace=False),
    start({"type": "constant", "u": 1.25, "kick": 0.01}),
    start({"type": "step", "u1": 2, "t_step": 100}),
    start({"type": "step", "u0": 1, "u1": 2, "t_step": 100, "ramp_in": 10}),
    start({"type": "ramp", "u0": None, "u1": 4.048, "duration": 5000}),
    start({"type": "staircase", "u_start": 2, "u_stop": 0.5, "step": 0.1, "dwell": 10}),
    start({"type": "csv", "rows": [[0, 1], [10, 1], [10, 2], [20, 2]], "source": "x.csv"}),
    '{"version": 1, "action": "stop"}',
]


@pytest.mark.parametrize("text", ROUND_TRIP)
def test_json_round_trip(text: str) -> None:
    """parse(command_to_json(cmd)) == cmd, and the JSON is a fixed point after one pass."""
    cmd = parse_command(text)
    out = command_to_json(cmd)
    again = parse_command(out)
    assert again == cmd
    assert command_to_json(again) == out
    json.loads(out, parse_constant=lambda tok: pytest.fail(f"non-standard token {tok}"))


def test_csv_path_is_resolved_and_recorded_as_rows(tmp_path: Path) -> None:
    """A relative csv path resolves against base_dir; the JSON echo carries the rows."""
    (tmp_path / "w.csv").write_text("t,U\n0,0.5\n100,0.5\n100,1.0\n200,1.0\n")
    cmd = parse_command(start({"type": "csv", "path": "w.csv", "kick": 0.01}), base_dir=tmp_path)
    out = command_to_json(cmd)
    (tmp_path / "w.csv").unlink()
    again = parse_command(out)
    assert again == cmd
    assert json.loads(out)["profile"]["rows"] == [[0.0, 0.5], [100.0, 0.5], [100.0, 1.0],
                                                  [200.0, 1.0]]
    assert str(tmp_path / "w.csv") in describe(cmd)


@pytest.mark.parametrize(("text", "parts"), [
    (EXAMPLE, ["start 'sweep-1'", "staircase 2 levels", "0.5 .. 0.6", "dwell 2000 tau",
               "kick 0.01", "total 4000 tau", "replaces"]),
    (start(sweep(kick=0.01)), ["start:", "sweep U=3 -> 10 -> 3 step 0.25 (57 levels)",
                               "total 114000 tau"]),
    (start({"type": "constant", "u": 2}, replace=False), ["constant U=2", "refused while"]),
    (start({"type": "ramp", "u1": 4, "duration": 50}), ["ramp U=current -> 4 over 50 tau"]),
    (start({"type": "step", "u1": 4, "t_step": 50}), ["step U=current -> 4 at 50 tau"]),
    ('{"action": "stop", "name": "r1"}', ["stop 'r1': hold the current wind"]),
    ('{"action": "stop", "u": 0}', ["stop: step to U=0 and hold"]),
    ('{"action": "stop", "u": 0, "ramp_in": 30}', ["stop: ramp to U=0 over 30 tau"]),
])
def test_describe_is_one_informative_line(text: str, parts: list[str]) -> None:
    """describe() names the action, experiment and the profile's key numbers on one line."""
    line = describe(parse_command(text))
    assert "\n" not in line
    for part in parts:
        assert part in line


def test_start_replaces_running_experiment_unless_told_not_to() -> None:
    """A start while one runs builds its schedule from t0; replace=false refuses instead."""
    cmd = parse_command(start(sweep(), name="b"))
    s = command_schedule(cmd, t0=1000.0, u_now=4.2, running="a")
    assert s.at(999.0) == 4.2 and s.at(1000.0) == 3.0
    keep = parse_command(start(sweep(), name="b", replace=False))
    assert command_schedule(keep, t0=0.0, u_now=0.0, running=None).at(0.0) == 3.0
    with pytest.raises(WindSpecError, match=r"start 'b' has replace=false but experiment 'a'"):
        command_schedule(keep, t0=0.0, u_now=0.0, running="a")
    with pytest.raises(WindSpecError, match=r"experiment \(unnamed\) is running"):
        command_schedule(keep, t0=0.0, u_now=0.0, running="")


def test_stop_holds_or_goes_to_u() -> None:
    """Stop holds u_now, steps to u, or ramps to u over ramp_in; no plateaus, no kicks."""
    hold = command_schedule(parse_command('{"action": "stop"}'), t0=50.0, u_now=3.3)
    assert hold.times == (50.0,) and hold.values == (3.3,)
    assert hold.plateaus == () and hold.kicks == ()
    step = command_schedule(parse_command('{"action": "stop", "u": 0}'), t0=50.0, u_now=3.3)
    assert step.at(49.0) == 3.3 and step.at(50.0) == 0.0
    ramp = command_schedule(parse_command('{"action": "stop", "u": 1, "ramp_in": 10}'),
                            t0=50.0, u_now=3.0)
    assert ramp.at(55.0) == pytest.approx(2.0, abs=1e-12)
    assert ramp.at(60.0) == 1.0


def _doc_blocks(lang: str) -> list[str]:
    doc = Path(__file__).parents[3] / "msgs_docs" / "wind_command_schema.md"
    return re.findall(rf"```{lang}\n(.*?)```", doc.read_text(encoding="utf-8"), flags=re.S)


def test_schema_document_examples_are_valid(tmp_path: Path) -> None:
    """Every JSON example in the schema document parses, round-trips and builds a schedule."""
    blocks = _doc_blocks("json")
    (csv_text,) = _doc_blocks("text")
    (tmp_path / "gust.csv").write_text(csv_text)
    assert len(blocks) >= 10
    by_name = {}
    for text in blocks:
        cmd = parse_command(text, base_dir=tmp_path)
        assert parse_command(command_to_json(cmd)) == cmd
        command_schedule(cmd, t0=100.0, u_now=0.0)
        if cmd.action == "start":
            by_name[cmd.name] = cmd.profile
    assert by_name["gust-file"].rows == by_name["gust"].rows  # type: ignore[union-attr]
    assert by_name["no-absorber"].duration == 32000.0  # type: ignore[union-attr]
    assert by_name["q1022-sweep"].duration == 117300.0  # type: ignore[union-attr]


def test_initial_state_round_trips_and_sets_the_state_at_the_start() -> None:
    """A start with an initial state keeps it through JSON and puts it in the schedule."""
    from seesaw_ros.wind.commands import command_schedule, command_to_json, parse_command

    text = ('{"action": "start", "profile": {"type": "constant", "u": 5}, '
            '"initial": {"psi": 0.4, "w": 6.5}}')
    cmd = parse_command(text)
    assert cmd.initial == (0.4, 0.0, 6.5, 0.0)
    assert parse_command(command_to_json(cmd)) == cmd
    states = command_schedule(cmd, t0=12.0, u_now=0.0).states
    assert [(s.t, s.state) for s in states] == [(12.0, (0.4, 0.0, 6.5, 0.0))]


@pytest.mark.parametrize(("initial", "match"), [
    ('{"psi": 2}', r"initial\.psi must be a finite number with \|psi\| <= INITIAL_MAX\['psi'\]"
                   r" = 1, got 2"),
    ('{"w": 25}', r"initial\.w must be a finite number with \|w\| <= INITIAL_MAX\['w'\] = 20"),
    ('{"x": 1}', r"initial\.x is not a state component \(allowed: psi, dpsi, w, dw\)"),
    ('{}', r"initial must be a mapping of psi, dpsi, w, dw"),
    ('{"psi": true}', r"initial\.psi must be a finite number"),
    ('[1, 2]', r"initial must be a mapping"),
])
def test_bad_initial_states_name_the_key(initial: str, match: str) -> None:
    """Each bad initial state is refused with the key, the value and the bound."""
    from seesaw_ros.wind.commands import parse_command

    with pytest.raises(WindSpecError, match=match):
        parse_command('{"action": "start", "profile": {"type": "constant", "u": 5}, '
                      f'"initial": {initial}}}')
    with pytest.raises(WindSpecError, match="'initial' is not a key of a 'stop' command"):
        parse_command('{"action": "stop", "initial": {"psi": 0.1}}')
