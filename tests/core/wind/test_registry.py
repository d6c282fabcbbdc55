"""Profile plug-ins: a class registered in one place is parsed, checked and documented."""

from __future__ import annotations

import json
import math
from dataclasses import KW_ONLY, dataclass
from typing import Any, ClassVar

import pytest

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.assemble import assemble, check_common
from seesaw_ros.wind.commands import command_to_json, parse_command
from seesaw_ros.wind.fields import KICK, TURBULENCE, WIND_SCHEMA, Key, check_wind, set_field
from seesaw_ros.wind.profiles import PROFILE_TYPES, ProfileBase, profile_from_dict, register
from seesaw_ros.wind.schedule import WindSchedule
from seesaw_ros.wind.schema import json_schema
from seesaw_ros.wind.turbulence import Turbulence


@dataclass(frozen=True)
class Hold(ProfileBase):
    """Hold ``u`` for ``dwell`` (a toy profile for this test)."""

    u: float
    dwell: float = 10.0
    _: KW_ONLY
    kick: float = 0.0
    turbulence: Turbulence | None = None
    kind: ClassVar[str] = "hold"
    keys: ClassVar[tuple[Key, ...]] = (
        Key("u", WIND_SCHEMA, "the wind", required=True),
        Key("dwell", {"type": "number"}, "how long, tau", default=10.0), KICK, TURBULENCE)

    def __post_init__(self) -> None:
        set_field(self, "u", check_wind(self.kind, "u", self.u))
        check_common(self, "dwell", "kick", "turbulence")

    @property
    def duration(self) -> float:
        return self.dwell

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        return assemble(t0, u_now, ramp_in=0.0, points=[(0.0, self.u), (self.dwell, self.u)],
                        plateaus=[(0.0, self.dwell, self.u)], kick=self.kick,
                        turbulence=self.turbulence)

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.kind, "u": self.u, "dwell": self.dwell, "kick": self.kick}

    def summary(self) -> str:
        return f"hold U={self.u:g} for {self.dwell:g} tau"


@pytest.fixture
def hold() -> Any:
    register(Hold)
    try:
        yield Hold
    finally:
        del PROFILE_TYPES["hold"]


def test_a_registered_profile_is_parsed_checked_and_in_the_schema(hold: Any) -> None:
    """register() is the one place: commands, key checks and the schema follow."""
    cmd = parse_command(json.dumps({"action": "start", "profile": {"type": "hold", "u": 2}}))
    assert cmd.profile == Hold(2.0)
    assert parse_command(command_to_json(cmd)) == cmd
    assert cmd.profile.schedule(5.0, 0.0).plateaus[0].t1 == 15.0
    with pytest.raises(WindSpecError, match=r"profile\.dwell must be > 0 tau, got -1\.0"):
        profile_from_dict({"type": "hold", "u": 2, "dwell": -1})
    with pytest.raises(WindSpecError, match=r"profile\.x is not a key of a 'hold' profile "
                                            r"\(allowed: type, u, dwell, kick, turbulence\)"):
        profile_from_dict({"type": "hold", "u": 2, "x": 1})
    with pytest.raises(WindSpecError, match=r"profile\.u is required for a 'hold' profile"):
        profile_from_dict({"type": "hold"})
    assert "hold" in json_schema()["$defs"]["profile_hold"]["properties"]["type"]["const"]
    with pytest.raises(ValueError, match="already registered"):
        register(Hold)
    assert math.isfinite(profile_from_dict({"type": "hold", "u": 1}).duration)
