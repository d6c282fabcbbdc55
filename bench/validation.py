"""Benchmark: the hand-written wind command checks against a pydantic v2 prototype.

Measures what issue 10 asks before choosing a validation library: the lines a model
declaration takes, import and per-command cost, and the error messages against every
rejection case of tests/core/wind/test_commands.py (regex still matching, key path kept).
The prototype covers the declarative part (types, ranges, unknown and missing keys,
the profile union); the checks it cannot declare (exact level grids, csv time order,
totals, csv files) would stay hand-written as validators. Prints figures; asserts
nothing. Needs ``pip install pydantic``. Run: ``.venv/bin/python bench/validation.py``.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

from figures_out import print_figures

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# --- the prototype (counted from here) -------------------------------------------------
PROTOTYPE = '''
from typing import Annotated, Literal, Union
from pydantic import BaseModel, ConfigDict, Field

Wind = Annotated[float, Field(ge=0.0, le=50.0, allow_inf_nan=False, strict=True)]
Interval = Annotated[float, Field(ge=1e-3, le=1e7, allow_inf_nan=False, strict=True)]
Zero = Annotated[float, Field(ge=0.0, le=1e7, allow_inf_nan=False, strict=True)]
Kick = Annotated[float, Field(ge=-1.0, le=1.0, allow_inf_nan=False, strict=True)]

class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

class Settle(Strict):
    tol: Annotated[float, Field(gt=0.0)]
    window: Annotated[float, Field(ge=62.8)] = 600.0
    every: Annotated[float, Field(gt=0.0)] = 200.0
    min_dwell: Annotated[float, Field(gt=0.0)] = 1000.0
    rest: Annotated[float, Field(ge=0.0)] = 0.0

class Buffeting(Strict):
    intensity: Annotated[float, Field(ge=0.0, le=1.0)]
    bandwidth: Annotated[float, Field(gt=0.0, le=100.0)] = 10.0

class Turbulence(Strict):
    intensity: Annotated[float, Field(ge=0.0, le=0.5)]
    seed: Annotated[int, Field(ge=0, le=2**63 - 1, strict=True)]
    model: Literal["von_karman", "white"] = "von_karman"
    time_scale: Annotated[float, Field(ge=0.01, le=1e4)] | None = None
    length_scale: Annotated[float, Field(gt=0.0, le=5e5)] | None = None
    buffeting: Buffeting | None = None

class Common(Strict):
    kick: Kick = 0.0
    turbulence: Turbulence | None = None

class Constant(Common):
    type: Literal["constant"]
    u: Wind
    ramp_in: Zero = 0.0

class Step(Common):
    type: Literal["step"]
    u0: Wind | None = None
    u1: Wind
    t_step: Interval
    ramp_in: Zero = 0.0

class Ramp(Common):
    type: Literal["ramp"]
    u0: Wind | None = None
    u1: Wind
    duration: Interval

class Levels(Common):
    dwell: Interval
    transition: Zero = 0.0
    ramp_in: Zero = 0.0
    settle: Settle | None = None

class Staircase(Levels):
    type: Literal["staircase"]
    levels: Annotated[list[Wind], Field(min_length=1, max_length=10000)] | None = None
    u_start: Wind | None = None
    u_stop: Wind | None = None
    step: Annotated[float, Field(ge=1e-6)] | None = None

class Sweep(Levels):
    type: Literal["sweep"]
    u_lo: Wind
    u_hi: Wind
    step: Annotated[float, Field(ge=1e-6)]

class Csv(Common):
    type: Literal["csv"]
    path: Annotated[str, Field(min_length=1)] | None = None
    rows: Annotated[list[tuple[Annotated[float, Field(ge=0)], Wind]],
                    Field(min_length=2, max_length=10000)] | None = None
    source: str = ""
    ramp_in: Zero = 0.0

Profile = Annotated[Union[Constant, Step, Ramp, Staircase, Sweep, Csv],
                    Field(discriminator="type")]
Name = Annotated[str, Field(max_length=128, pattern=r"^[^\\x00-\\x1f\\x7f]*$")]
Id = Annotated[str, Field(max_length=128, pattern=r'^[^"\\\\\\x00-\\x1f]*$')]

class Start(Strict):
    action: Literal["start"]
    version: Literal[1] = 1
    id: Id = ""
    name: Name = ""
    profile: Profile
    replace: Annotated[bool, Field(strict=True)] = True
    initial: dict[Literal["psi", "dpsi", "w", "dw"], float] | None = None

class Stop(Strict):
    action: Literal["stop"]
    version: Literal[1] = 1
    id: Id = ""
    name: Name = ""
    u: Wind | None = None
    ramp_in: Zero = 0.0

class Command(BaseModel):
    root: Annotated[Union[Start, Stop], Field(discriminator="action")]
'''
# --- end of the prototype --------------------------------------------------------------

COMMAND = json.dumps({"action": "start", "name": "sweep-1", "profile": {
    "type": "sweep", "u_lo": 3.0, "u_hi": 10.0, "step": 0.25, "dwell": 2000, "kick": 0.001,
    "settle": {"tol": 1e-5}, "turbulence": {"intensity": 0.05, "time_scale": 10, "seed": 1}}})


def _import_seconds(module: str) -> float:
    code = f"import time; t = time.perf_counter(); import {module}; print(time.perf_counter() - t)"
    runs = [float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                                 text=True, cwd=ROOT).stdout) for _ in range(3)]
    return min(runs)


def _hand_lines() -> int:
    """Non-blank, non-comment lines (code and docstrings) of the modules that hold the checks."""
    total = 0
    for name in ("fields.py", "commands.py", "registry.py", "settle.py", "turbulence.py"):
        text = (ROOT / "seesaw_ros" / "wind" / name).read_text()
        total += sum(1 for line in text.splitlines()
                     if line.strip() and not line.strip().startswith("#"))
    return total


def _key_of(pattern: str) -> str | None:
    """The key path a test's expected message names (``profile.levels[1]``), if any."""
    plain = pattern.replace("\\", "")
    m = re.search(r"(profile(?:\.[A-Za-z_]+(?:\[\d+\])?)*)", plain)
    if m:
        return m.group(1)
    m = re.search(r"'([a-z_]+)'|\b(u|ramp_in|name|version|replace|action)\b", plain)
    return (m.group(1) or m.group(2)) if m else None


def main() -> None:
    """Run and print the figures."""
    import pydantic

    from seesaw_ros.errors import WindSpecError
    from seesaw_ros.wind.commands import parse_command
    from tests.core.wind.test_commands import BAD

    ns: dict = {}
    t0 = time.perf_counter()
    exec(compile(PROTOTYPE, "prototype", "exec", dont_inherit=True), ns)
    build = time.perf_counter() - t0
    model = ns["Command"]

    def validate(text: str):
        return model.model_validate({"root": json.loads(text)})

    n = 2000
    t0 = time.perf_counter()
    for _ in range(n):
        parse_command(COMMAND)
    hand = (time.perf_counter() - t0) / n
    # The profile without the turbulence key the prototype also has, for the same work.
    t0 = time.perf_counter()
    for _ in range(n):
        validate(COMMAND)
    pyd = (time.perf_counter() - t0) / n

    accepted = matched = kept = named = 0
    for text, pattern in BAD:
        key = _key_of(pattern)
        try:
            parse_command(text)
        except WindSpecError:
            pass
        try:
            validate(text)
            accepted += 1
            continue
        except pydantic.ValidationError as exc:
            first = exc.errors()[0]
            loc = ".".join(str(x) for x in first["loc"][1:])
            msg = f"wind command: {loc} {first['msg']}"
        except (ValueError, RecursionError) as exc:
            msg = f"wind command is not valid JSON: {exc}"
            loc = ""
        matched += bool(re.search(pattern, msg))
        if key is not None:
            named += 1
            flat = re.sub(r"\.(\d+)", r"[\1]", loc)
            kept += key.split(".", 1)[-1] in flat or key in flat
    print_figures({
        "prototype_lines": sum(1 for line in PROTOTYPE.splitlines() if line.strip()),
        "wind_validation_module_lines": _hand_lines(),
        "import_pydantic_s": _import_seconds("pydantic"),
        "import_wind_commands_s": _import_seconds("seesaw_ros.wind.commands"),
        "prototype_model_build_s": build,
        "per_command_hand_us": hand * 1e6,
        "per_command_pydantic_us": pyd * 1e6,
        "bad_cases": len(BAD),
        "bad_accepted_by_pydantic": accepted,
        "messages_matching_current_tests": matched,
        "cases_naming_a_key": named,
        "key_path_kept_by_pydantic": kept,
        "pydantic_version": pydantic.VERSION,
    })


if __name__ == "__main__":
    main()
