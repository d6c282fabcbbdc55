"""Wind: piecewise-linear schedules, experiment profiles, turbulence and the command schema.

The names below load their module on first use: ``seesaw_ros.wind.schedule`` alone (what
the simulator needs) does not load the profiles and the rest (their envelope loop brought
scipy.stats, 0.8 s of the simulator's 1.3 s start-up, until the prediction stopped using
it; the profiles alone take 0.07 s more now).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from seesaw_ros.lazy_exports import lazy_getattr

if TYPE_CHECKING:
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

#: Exported name -> the module of this package that defines it.
_MODULES = {
    **dict.fromkeys(("WindCommand", "command_from_dict", "command_schedule", "command_to_dict",
                     "command_to_json", "describe", "parse_command"), "commands"),
    **dict.fromkeys(("PROFILE_TYPES", "Constant", "CsvProfile", "Profile", "Ramp", "Staircase",
                     "Step", "Sweep", "profile_from_dict", "register"), "profiles"),
    **dict.fromkeys(("GustSegment", "Kick", "Plateau", "WindSchedule"), "schedule"),
    **dict.fromkeys(("Buffeting", "Turbulence", "turbulence_from_dict"), "turbulence"),
}


__getattr__ = lazy_getattr(__name__, _MODULES)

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
