"""Model parameters as ROS parameters: declare from a preset/file, validate changes."""

from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.parameter import Parameter

from seesaw_ros.model.parameters import SCALAR_KEYS, ModelParameters, load_parameters, preset

#: ROS parameter name of each model field (ROS names cannot hold the alias 'Q').
MODEL_KEYS = (*SCALAR_KEYS, "cn")


def declare_model_parameters(node: Node) -> ModelParameters:
    """Declare ``preset``, ``params_file`` and one parameter per model field.

    Each model field defaults to its value in the preset (plus file), so ``-p q:=1.022``
    overrides one value on top. Raises :class:`~seesaw_ros.errors.ParameterError` on a bad
    value, naming it.
    """
    name: str = node.declare_parameter("preset", "paper",
                                  ParameterDescriptor(description="model preset")).value
    path: str = node.declare_parameter(
        "params_file", "", ParameterDescriptor(description="YAML/JSON model parameter file")
    ).value
    base = preset(name)
    if path:
        base = load_parameters(path, base=base)
    values: dict[str, Any] = {}
    for key, default in base.to_dict().items():
        if key == "cn":
            default = [float(c) for c in default]
        values[key] = node.declare_parameter(key, default).value
    values["cn"] = list(values["cn"])
    return base.replace(**values)


def model_changes(current: ModelParameters, params: list[Parameter]) -> ModelParameters | None:
    """The model parameters after ``params`` are applied, or None if none of them is one.

    Raises :class:`~seesaw_ros.errors.ParameterError` if the result would be invalid.
    """
    changes = {p.name: (list(p.value) if p.name == "cn" else p.value)
               for p in params if p.name in MODEL_KEYS}
    return current.replace(**changes) if changes else None
