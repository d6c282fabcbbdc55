"""Wind: piecewise-linear schedules, experiment profiles, turbulence and the command schema."""

from seesaw_ros.wind.commands import (
    WindCommand,
    command_from_dict,
    command_schedule,
    command_to_dict,
    command_to_json,
    describe,
    parse_command,
)
from seesaw_ros.wind.profiles import (
    PROFILE_TYPES,
    Constant,
    CsvProfile,
    Profile,
    Ramp,
    Staircase,
    Step,
    Sweep,
    profile_from_dict,
    register,
)
from seesaw_ros.wind.schedule import GustSegment, Kick, Plateau, WindSchedule
from seesaw_ros.wind.turbulence import Buffeting, Turbulence, turbulence_from_dict

__all__ = [
    "PROFILE_TYPES",
    "Buffeting",
    "Constant",
    "CsvProfile",
    "GustSegment",
    "Kick",
    "Plateau",
    "Profile",
    "Ramp",
    "Staircase",
    "Step",
    "Sweep",
    "Turbulence",
    "WindCommand",
    "WindSchedule",
    "command_from_dict",
    "command_schedule",
    "command_to_dict",
    "command_to_json",
    "describe",
    "parse_command",
    "profile_from_dict",
    "register",
    "turbulence_from_dict",
]
