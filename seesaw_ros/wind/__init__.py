"""Wind: piecewise-linear schedules, experiment profiles and the command schema."""

from seesaw_ros.wind.schedule import Kick, Plateau, WindSchedule

__all__ = ["Kick", "Plateau", "WindSchedule"]
