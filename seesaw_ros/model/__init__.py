"""The seesaw-with-absorber model: parameters, physical conversion and equations of motion."""

from seesaw_ros.model.parameters import (
    ModelParameters, from_mapping, load_parameters, preset, resolve,
)

__all__ = ["ModelParameters", "from_mapping", "load_parameters", "preset", "resolve"]
