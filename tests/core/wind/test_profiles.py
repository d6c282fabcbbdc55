"""Wind profiles: the schedules they build, exact level grids, csv input and validation.

Schedule values are compared exactly where the schedule holds a breakpoint value, and
to 1e-12 absolute where it interpolates.
"""

from __future__ import annotations

import math
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.profiles import (
    KICK_MAX,
    MAX_CSV_BYTES,
    MAX_LEVELS,
    U_MAX,
    Constant,
    CsvProfile,
    Ramp,
    Staircase,
    Step,
    Sweep,
    profile_from_dict,
)

T0 = 1234.5  # a start time that is not 0, so relative/absolute mix-ups show


# ---- constant, step, ramp ------------------------------------------------------------


def test_constant_steps_from_current_wind_at_t0() -> None:
    """Constant jumps from u_now to u at t0, with one plateau to infinity and a kick at t0."""
    s = Constant(2.0, kick=0.01).schedule(T0, 0.5)
    assert s.at(T0 - 1.0) == 0.5
    assert s.at(T0) == 2.0 and s.at(T0 + 1e6) == 2.0
    assert [(p.t0, p.t1, p.u, p.leg) for p in s.plateaus] == [(T0, math.inf, 2.0, "up")]
    assert [(k.t, k.dpsi) for k in s.kicks] == [(T0, 0.01)]
    assert Constant(2.0).duration == math.inf


def test_constant_ramp_in_ramps_linearly_from_current_wind() -> None:
    """With ramp_in the wind goes linearly from u_now to u; the plateau starts after it."""
    s = Constant(1.0, ramp_in=100.0).schedule(T0, 3.0)
    for f in (0.0, 0.25, 0.5, 1.0):
        assert s.at(T0 + f * 100.0) == pytest.approx(3.0 + f * (1.0 - 3.0), abs=1e-12)
    assert s.plateaus[0].t0 == T0 + 100.0
    assert s.plateaus[0].leg == "down"
    assert s.kicks == ()


def test_step_holds_then_steps() -> None:
    """Step holds u0 until t0 + t_step, then u1; two plateaus with legs, kicks at both."""
    s = Step(1.0, 4.0, 500.0, kick=0.02).schedule(T0, 1.0)
    assert s.at(T0 + 499.999) == 1.0
    assert s.at(T0 + 500.0) == 4.0
    assert s.at(T0 + 1e5) == 4.0
    assert [(p.t0, p.t1, p.u, p.leg) for p in s.plateaus] == [
        (T0, T0 + 500.0, 1.0, "flat"), (T0 + 500.0, math.inf, 4.0, "up")]
    assert [k.t for k in s.kicks] == [T0, T0 + 500.0]
    assert Step(1.0, 4.0, 500.0).duration == math.inf


def test_step_without_u0_holds_current_wind() -> None:
    """Step(u0=None) holds the wind applied at the start."""
    s = Step(None, 0.0, 10.0).schedule(T0, 2.5)
    assert s.at(T0 + 5.0) == 2.5
    assert s.at(T0 + 10.0) == 0.0
    assert [p.leg for p in s.plateaus] == ["flat", "down"]


def test_ramp_is_linear_and_then_holds() -> None:
    """Ramp interpolates u0 -> u1 over duration (1e-12), holds u1 after; kick at its start."""
    r = Ramp(0.5, 2.0, 1000.0, kick=0.01)
    s = r.schedule(T0, 0.0)
    f = np.linspace(0.0, 1.0, 41)
    np.testing.assert_allclose(s.at(T0 + f * 1000.0), 0.5 + f * 1.5, rtol=0, atol=1e-12)
    assert s.at(T0 + 2000.0) == 2.0
    assert s.plateaus == ()
    assert [(k.t, k.dpsi) for k in s.kicks] == [(T0, 0.01)]
    assert r.duration == 1000.0


def test_ramp_without_u0_starts_from_current_wind() -> None:
    """Ramp(u0=None) is continuous with the wind already applied."""
    s = Ramp(None, 3.0, 100.0).schedule(T0, 1.0)
    assert s.times == (T0, T0 + 100.0)
    assert s.values == (1.0, 3.0)


# ---- staircase and sweep ---------------------------------------------------------------


def test_paper_staircase_levels_are_the_decimal_grid() -> None:
    """0.5..2.0 step 0.1 gives the 16 doubles nearest to 0.5, 0.6, ..., 2.0.

    Reference: (5 + i) / 10, an IEEE-correctly-rounded quotient of exact integers.
    """
    st = Staircase.from_range(0.5, 2.0, 0.1, 2000.0, kick=0.01)
    assert st.levels == tuple((5 + i) / 10 for i in range(16))
    assert st.levels == tuple(round(0.5 + i * 0.1, 12) for i in range(16))
    # Naive accumulation drifts; the grid must not.
    acc = [0.5]
    for _ in range(15):
        acc.append(acc[-1] + 0.1)
    assert tuple(acc) != st.levels
    assert st.duration == 16 * 2000.0


def test_staircase_schedule_values_plateaus_and_kicks() -> None:
    """Each level holds for dwell from t0 + i*dwell, steps at boundaries, kick at each start."""
    st = Staircase.from_range(0.5, 2.0, 0.1, 2000.0, kick=0.01)
    s = st.schedule(T0, 0.0)
    assert s.at(T0 - 1.0) == 0.0
    for i, u in enumerate(st.levels):
        start = T0 + i * 2000.0
        assert s.at(start) == u
        assert s.at(start + 1999.0) == u
        assert s.plateaus[i].t0 == start and s.plateaus[i].u == u
        assert s.plateaus[i].t1 == T0 + (i + 1) * 2000.0
        assert s.plateaus[i].leg == "up"
        assert s.kicks[i].t == start and s.kicks[i].dpsi == 0.01
    assert len(s.kicks) == 16
    assert s.end == T0 + 32000.0
    assert s.at(T0 + 1e6) == 2.0


def test_staircase_plateaus_tile_without_gaps_at_large_t0() -> None:
    """With steps, each plateau ends exactly where the next starts, even at t0 = 1e6 + 0.1."""
    s = Staircase((1.0, 1.1, 1.2, 1.3), 0.1).schedule(1e6 + 0.1, 1.0)
    for a, b in zip(s.plateaus, s.plateaus[1:]):
        assert a.t1 == b.t0
    assert all(k1 <= k2 for k1, k2 in zip(s.times, s.times[1:]))


def test_staircase_transition_ramps_between_levels() -> None:
    """A transition ramps linearly between levels; plateaus hold dwell after each ramp."""
    st = Staircase((1.0, 2.0, 1.5), 100.0, transition=10.0, kick=0.005)
    s = st.schedule(T0, 1.0)
    assert st.duration == 3 * 100.0 + 2 * 10.0
    assert s.at(T0 + 105.0) == pytest.approx(1.5, abs=1e-12)
    assert s.at(T0 + 110.0) == 2.0
    assert s.at(T0 + 215.0) == pytest.approx(1.75, abs=1e-12)
    assert [(p.t0, p.t1, p.u, p.leg) for p in s.plateaus] == [
        (T0, T0 + 100.0, 1.0, "flat"), (T0 + 110.0, T0 + 210.0, 2.0, "up"),
        (T0 + 220.0, T0 + 320.0, 1.5, "down")]
    assert [k.t for k in s.kicks] == [p.t0 for p in s.plateaus]


def test_staircase_ramp_in_delays_the_body() -> None:
    """ramp_in shifts every level and kick by ramp_in; the lead-in is linear from u_now."""
    s = Staircase((2.0, 3.0), 50.0, kick=0.01, ramp_in=20.0).schedule(T0, 0.0)
    assert s.at(T0 + 10.0) == pytest.approx(1.0, abs=1e-12)
    assert [k.t for k in s.kicks] == [T0 + 20.0, T0 + 70.0]
    assert s.end == T0 + 120.0


def test_descending_staircase_and_repeated_levels_get_down_and_flat_legs() -> None:
    """Legs compare each level with the previous one (the first with u_now)."""
    down = Staircase.from_range(2.0, 1.0, 0.25, 10.0)
    assert down.levels == (2.0, 1.75, 1.5, 1.25, 1.0)
    assert [p.leg for p in down.schedule(0.0, 3.0).plateaus] == ["down"] * 5
    flat = Staircase((1.0, 1.0, 2.0), 10.0).schedule(0.0, 1.0)
    assert [p.leg for p in flat.plateaus] == ["flat", "flat", "up"]


def test_range_with_inexact_binary_ratio_is_accepted() -> None:
    """1.5 / 0.3 is 5.000000000000001 in floats; the grid still has 6 exact levels."""
    assert Staircase.from_range(0.5, 2.0, 0.3, 10.0).levels == tuple(
        (5 + 3 * i) / 10 for i in range(6))


def test_single_level_range() -> None:
    """u_start == u_stop is one level."""
    assert Staircase.from_range(1.5, 1.5, 0.1, 10.0).levels == (1.5,)


@pytest.mark.parametrize(("lo", "hi", "step", "den", "first"), [
    (3.0, 10.0, 0.25, 4, 12), (3.0, 10.0, 0.5, 2, 6), (0.5, 2.0, 0.1, 10, 5),
    (0.3, 0.9, 0.1, 10, 3),
])
def test_sweep_levels_bit_identical_up_and_down(lo: float, hi: float, step: float, den: int,
                                                first: int) -> None:
    """Sweep levels are the decimal grid ((first + i)/den), the down leg repeats them exactly."""
    sw = Sweep(lo, hi, step, 2000.0, kick=0.01)
    n = round((hi - lo) / step)
    up = tuple((first + i) / den for i in range(n + 1))
    assert sw.levels == up + up[-2::-1]
    assert len(sw.levels) == 2 * n + 1
    assert sw.levels.count(hi) == 1 and sw.levels.count(lo) == 2
    for i in range(n):
        assert sw.levels[i].hex() == sw.levels[2 * n - i].hex()
    s = sw.schedule(T0, 0.0)
    legs = [p.leg for p in s.plateaus]
    assert legs == ["up"] * (n + 1) + ["down"] * n
    assert [k.t for k in s.kicks] == [p.t0 for p in s.plateaus]
    assert sw.duration == (2 * n + 1) * 2000.0


def test_q1022_sweep_hits_4_5_on_both_legs() -> None:
    """The Q=1.022 sweep 3..10 step 0.25 has U=4.5 once on each leg, as the same double."""
    s = Sweep(3.0, 10.0, 0.25, 2000.0, kick=0.01).schedule(0.0, 0.0)
    at45 = [p for p in s.plateaus if p.u == 4.5]
    assert [p.leg for p in at45] == ["up", "down"]
    assert len(s.plateaus) == 57


def test_sweep_transition() -> None:
    """A sweep with a transition ramps between levels and keeps plateau length dwell."""
    s = Sweep(1.0, 2.0, 0.5, 100.0, transition=20.0).schedule(0.0, 1.0)
    assert [(p.t0, p.t1, p.u) for p in s.plateaus] == [
        (0.0, 100.0, 1.0), (120.0, 220.0, 1.5), (240.0, 340.0, 2.0), (360.0, 460.0, 1.5),
        (480.0, 580.0, 1.0)]
    assert s.at(110.0) == pytest.approx(1.25, abs=1e-12)


def test_grid_against_decimal_reference_for_awkward_steps() -> None:
    """Levels equal float(Decimal(start) + i*Decimal(step)) for non-terminating binaries."""
    st = Staircase.from_range(0.07, 9.97, 0.33, 1.0)
    ref = tuple(float(Decimal("0.07") + i * Decimal("0.33")) for i in range(31))
    assert st.levels == (*ref[:-1], 9.97)
    assert st.levels[-1] == ref[-1]


# ---- csv --------------------------------------------------------------------------------


def test_csv_with_header_plateaus_and_steps() -> None:
    """Runs of equal U are plateaus; two rows at one time are a step."""
    c = CsvProfile.from_text("# wind\nt,U\n0,1\n100,1\n100,2\n\n200,2\n300,3\n", kick=0.01)
    assert c.duration == 300.0
    s = c.schedule(T0, 0.0)
    assert s.at(T0 + 50.0) == 1.0
    assert s.at(T0 + 100.0) == 2.0
    assert s.at(T0 + 250.0) == pytest.approx(2.5, abs=1e-12)
    assert [(p.t0, p.t1, p.u, p.leg) for p in s.plateaus] == [
        (T0, T0 + 100.0, 1.0, "up"), (T0 + 100.0, T0 + 200.0, 2.0, "up")]
    assert [k.t for k in s.kicks] == [T0, T0 + 100.0]


def test_csv_without_header_and_with_swapped_header_agree() -> None:
    """A headerless t,U file and a U,t file with header give the same rows."""
    a = CsvProfile.from_text("0, 0.5\n10, 1.5\n")
    b = CsvProfile.from_text("U,tau\n0.5,0\n1.5,10\n")
    assert a.rows == b.rows == ((0.0, 0.5), (10.0, 1.5))
    assert a.schedule(0.0, 0.5).plateaus == ()


def test_csv_without_plateaus_kicks_once_at_start() -> None:
    """A csv with no constant run gets a single kick at the start of its body."""
    s = CsvProfile(((0.0, 1.0), (10.0, 2.0)), kick=0.01, ramp_in=5.0).schedule(T0, 0.0)
    assert [k.t for k in s.kicks] == [T0 + 5.0]


def test_csv_from_path_records_source(tmp_path: Path) -> None:
    """from_path reads the file; source names it; to_dict carries the rows themselves."""
    f = tmp_path / "w.csv"
    f.write_text("t,U\n0,1\n50,2\n")
    c = CsvProfile.from_path(f)
    assert c.source == str(f)
    d = c.to_dict()
    assert d["rows"] == [[0.0, 1.0], [50.0, 2.0]]
    assert profile_from_dict(d) == c


@pytest.mark.parametrize(("text", "match"), [
    ("t,U\n0,1\n10,x\n", r"line 3: not a pair of numbers t,U$"),
    ("0,1,2\n", r"line 1: expected 2 columns t,U, got 3$"),
    ("time,wind\n0,1\n5,1\n", r"line 1: header must name columns t and U$"),
    ("t,U\n", r"no data rows"),
    ("0,1\n", r"at least two rows, got 1"),
    ("5,1\n10,1\n", r"line 1: t must be 0 \(times are relative to the start\), got 5\.0"),
    ("-1,1\n10,1\n", r"line 1: t must be 0 .*got -1\.0"),
    ("0,1\n10,1\n5,1\n", r"line 3: t = 5\.0 is before the previous time 10\.0"),
    ("0,1\n10,1\n10.0001,1\n", r"line 3: t = 10\.0001 is 0\.0001 tau after .*MIN_INTERVAL"),
    ("0,1\n10,1\n10,2\n10,3\n", r"line 4: t = 10\.0 is the third row at that time"),
    ("0,1\n10,-0.5\n", r"line 2: U must be >= 0 \(wind cannot be negative\), got -0\.5"),
    ("0,1\n10,51\n", r"line 2: U must be <= U_MAX = 50, got 51\.0"),
    ("0,1\n10,nan\n", r"line 2: U must be a finite number, got nan"),
    ("0,1\ninf,1\n", r"line 2: t must be a finite number, got inf"),
    ("0,1\n2e7,1\n", r"line 2: t must be <= MAX_DURATION"),
    ("0,1\n0,2\n", r"line 2: t = 0\.0 ends the profile where it starts"),
])
def test_csv_errors_name_the_line(text: str, match: str) -> None:
    """Every csv defect is a WindSpecError naming the line and value."""
    with pytest.raises(WindSpecError, match=match):
        CsvProfile.from_text(text, source="w.csv")


def test_csv_too_many_rows() -> None:
    """More than MAX_LEVELS rows is refused."""
    text = "\n".join(f"{i},1" for i in range(MAX_LEVELS + 1))
    with pytest.raises(WindSpecError, match=f"more than MAX_LEVELS = {MAX_LEVELS} rows"):
        CsvProfile.from_text(text)


def test_csv_file_errors(tmp_path: Path) -> None:
    """A missing file or one larger than MAX_CSV_BYTES is refused, naming the path."""
    with pytest.raises(WindSpecError, match=r"csv file '.*nope\.csv' cannot be read"):
        CsvProfile.from_path(tmp_path / "nope.csv")
    big = tmp_path / "big.csv"
    big.write_bytes(b"#" * (MAX_CSV_BYTES + 1))
    with pytest.raises(WindSpecError, match=r"big\.csv' is \d+ bytes; the limit is 2000000 bytes"):
        CsvProfile.from_path(big)


# ---- dict round trip and validation -------------------------------------------------------

PROFILES = [
    Constant(1.5, kick=0.01, ramp_in=10.0),
    Step(None, 2.0, 100.0),
    Step(1.0, 2.0, 100.0, kick=-0.01, ramp_in=5.0),
    Ramp(None, 2.0, 100.0),
    Ramp(0.5, 2.0, 100.0, kick=0.01),
    Staircase.from_range(0.5, 2.0, 0.1, 2000.0, kick=0.01),
    Staircase((1.0, 3.0, 2.0), 10.0, transition=2.0, ramp_in=1.0),
    Sweep(3.0, 10.0, 0.25, 2000.0, kick=0.01, transition=50.0, ramp_in=100.0),
    CsvProfile(((0.0, 1.0), (10.0, 1.0), (10.0, 2.0), (20.0, 3.0)), source="x.csv"),
]


@pytest.mark.parametrize("p", PROFILES, ids=lambda p: p.kind)
def test_dict_round_trip(p: object) -> None:
    """profile_from_dict(p.to_dict()) == p and builds the same schedule."""
    q = profile_from_dict(p.to_dict())  # type: ignore[attr-defined]
    assert q == p
    assert q.schedule(7.0, 0.3) == p.schedule(7.0, 0.3)  # type: ignore[attr-defined]
    assert isinstance(p.summary(), str) and "\n" not in p.summary()  # type: ignore[attr-defined]


@pytest.mark.parametrize(("make", "match"), [
    (lambda: Constant(-0.1), r"constant\.u must be >= 0 \(wind cannot be negative\)"),
    (lambda: Constant(U_MAX + 1), r"constant\.u must be <= U_MAX = 50, got 51\.0"),
    (lambda: Constant(math.nan), r"constant\.u must be a finite number, got nan"),
    (lambda: Constant(True), r"constant\.u must be a finite number, got True"),
    (lambda: Constant("1.0"), r"constant\.u must be a finite number, got '1\.0'"),
    (lambda: Constant(1.0, kick=KICK_MAX * 2), r"constant\.kick must satisfy \|kick\| <= "),
    (lambda: Constant(1.0, ramp_in=-1.0), r"constant\.ramp_in must be >= 0 tau, got -1\.0"),
    (lambda: Step(1.0, 2.0, 0.0), r"step\.t_step must be > 0 tau, got 0\.0"),
    (lambda: Ramp(1.0, 2.0, 1e-4), r"ramp\.duration must be >= MIN_INTERVAL = 0\.001 tau"),
    (lambda: Ramp(1.0, 2.0, 2e7), r"ramp\.duration must be <= MAX_DURATION = 1e\+07 tau"),
    (lambda: Staircase((), 1.0), r"staircase\.levels must hold at least one level"),
    (lambda: Staircase(1.0, 1.0), r"staircase\.levels must be a list, got 1\.0"),
    (lambda: Staircase((1.0, -2.0), 1.0), r"staircase\.levels\[1\] must be >= 0"),
    (lambda: Staircase((1.0,) * (MAX_LEVELS + 1), 1.0),
     r"staircase\.levels has 10001 levels, more than MAX_LEVELS = 10000"),
    (lambda: Staircase((1.0,) * 1000, 20000.0),
     r"staircase: total duration 2e\+07 tau exceeds MAX_DURATION"),
    (lambda: Staircase((1.0,), 1.0, transition=1e-5),
     r"staircase\.transition must be >= MIN_INTERVAL = 0\.001 tau \(or 0\)"),
    (lambda: Staircase.from_range(0.5, 2.0, 0.4, 1.0),
     r"staircase\.step = 0\.4 does not divide the range 0\.5\.\.2\.0"),
    (lambda: Staircase.from_range(0.0, 50.0, 0.001, 1.0),
     r"staircase\.step = 0\.001 makes 50001 levels .* more than MAX_LEVELS"),
    (lambda: Staircase.from_range(1.0, 1.0, 1e-9, 1.0), r"staircase\.step must be >= MIN_STEP"),
    (lambda: Staircase.from_range(1.0, 2.0, -0.1, 1.0), r"staircase\.step must be >= MIN_STEP"),
    (lambda: Sweep(3.0, 3.0, 0.25, 1.0), r"sweep\.u_hi must be > u_lo = 3\.0, got 3\.0"),
    (lambda: Sweep(3.0, 10.0, 0.3, 1.0), r"sweep\.step = 0\.3 does not divide"),
    (lambda: Sweep(0.0, 40.0, 0.005, 1.0),
     r"sweep\.step = 0\.005 makes 16001 levels up and down, more than MAX_LEVELS"),
    (lambda: Sweep(3.0, 10.0, 0.25, 0.0), r"sweep\.dwell must be > 0 tau, got 0\.0"),
    (lambda: Sweep(3.0, 10.0, 0.25, 1e6), r"sweep: total duration 5\.7e\+07 tau exceeds"),
    (lambda: CsvProfile(((0.0, 1.0), (1.0,))), r"csv\.rows\[1\] must be a \[t, U\] pair"),
    (lambda: CsvProfile(((0.0, 1.0), (1.0, 1.0)), source=3), r"csv\.source must be a string"),
])
def test_constructor_rejects(make: object, match: str) -> None:
    """Direct construction validates every field and names it."""
    with pytest.raises(WindSpecError, match=match):
        make()  # type: ignore[operator]


@pytest.mark.parametrize(("t0", "u_now", "match"), [
    (-1.0, 0.0, r"schedule\.t0 must be >= 0, got -1\.0"),
    (math.inf, 0.0, r"schedule\.t0 must be a finite number, got inf"),
    (0.0, math.nan, r"schedule\.u_now must be a finite number, got nan"),
    (0.0, -1.0, r"schedule\.u_now must be >= 0, got -1\.0"),
])
def test_schedule_rejects_bad_start(t0: float, u_now: float, match: str) -> None:
    """schedule() refuses a bad start time or current wind."""
    with pytest.raises(WindSpecError, match=match):
        Staircase((1.0,), 1.0).schedule(t0, u_now)

