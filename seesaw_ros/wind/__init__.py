"""Wind: piecewise-linear schedules, experiment profiles and the command schema."""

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
)
from seesaw_ros.wind.schedule import Kick, Plateau, WindSchedule

__all__ = [
    "PROFILE_TYPES",
    "Constant",
    "CsvProfile",
    "Kick",
    "Plateau",
    "Profile",
    "Ramp",
    "Staircase",
    "Step",
    "Sweep",
    "WindCommand",
    "WindSchedule",
    "command_from_dict",
    "command_schedule",
    "command_to_dict",
    "command_to_json",
    "describe",
    "parse_command",
    "profile_from_dict",
]
