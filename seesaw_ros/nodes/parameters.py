"""Node parameters as ROS users expect: declared with descriptors from one table.

Every parameter of :mod:`seesaw_ros.node_parameters` is declared with a
``ParameterDescriptor`` (description, range, read-only), so rclpy enforces them and
``ros2 param describe`` shows them. Before anything is declared, the node's overrides
(``-p``, ``--params-file``) are resolved as ``seesaw-rig up`` resolves them: aliases
(``Q:=1.3``) name their parameter, an integer for a double becomes a double, and a name no
rig node knows stops the node with an error naming the closest ones. A set-parameters
request is treated alike: aliases and integers are converted before rclpy checks it, and
what a descriptor cannot say (open bounds, finiteness, choices) is checked after.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from seesaw_ros.errors import ParameterError, close_matches
from seesaw_ros.model.parameters import SCALAR_KEYS, ModelParameters, from_mapping
from seesaw_ros.node_parameters import (
    NODE_NAMES, ParamSpec, check, coerce, model_base, node_values, resolve_name, specs,
    unknown_names,
)

#: ROS parameter name of each model field.
MODEL_KEYS = (*SCALAR_KEYS, "cn")

_TYPES = {"bool": Parameter.Type.BOOL, "integer": Parameter.Type.INTEGER,
          "double": Parameter.Type.DOUBLE, "string": Parameter.Type.STRING,
          "double_array": Parameter.Type.DOUBLE_ARRAY,
          "string_array": Parameter.Type.STRING_ARRAY}


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """The ROS descriptor of ``spec``: type, description, range, read-only, constraints."""
    d = ParameterDescriptor(name=spec.name, type=_TYPES[spec.type].value,
                            description=spec.description, read_only=spec.read_only,
                            additional_constraints=spec.constraints())
    if spec.low is None and spec.high is None:
        return d
    if spec.type == "double":
        d.floating_point_range = [FloatingPointRange(
            from_value=-math.inf if spec.low is None else float(spec.low),
            to_value=math.inf if spec.high is None else float(spec.high), step=0.0)]
    elif spec.type == "integer":
        d.integer_range = [IntegerRange(
            from_value=-(2**63) if spec.low is None else int(spec.low),
            to_value=2**63 - 1 if spec.high is None else int(spec.high), step=1)]
    return d


def _overrides(node: Node) -> dict[str, Parameter]:
    # rclpy has no public access to the overrides it read from -p and --params-file.
    return node._parameter_overrides


def declare_node_parameters(node: Node, short: str) -> dict[str, Any]:
    """Declare every parameter of node ``short`` (``'simulator'``...); their values by name.

    Overrides of names the node does not have are left for :func:`check_overrides`.

    Raises:
        ParameterError: a name given twice (by an alias), or a bad value, naming the
            parameter.
    """
    table = specs(short)
    overrides = _overrides(node)
    mine: dict[str, Any] = {}
    for name, param in overrides.items():
        try:
            resolve_name(short, name)
        except ParameterError:
            continue  # rclpy's, another node's (a /** file), or unknown: check_overrides
        mine[name] = param.value
    fixed = node_values(short, {k: v for k, v in mine.items()
                                if resolve_name(short, k) in ("preset", "params_file")})
    base = model_base(fixed) if short == "simulator" else None
    values = node_values(short, mine, base=base)
    for name in mine:
        if name not in values:
            del overrides[name]  # an alias: its value is under the parameter's name now
    for name, value in values.items():
        overrides[name] = Parameter(name, _TYPES[table[name].type], value)
    defaults = base.to_dict() if base is not None else {}
    out = {}
    for spec in table.values():
        default = defaults.get(spec.name, spec.default)
        value = _TYPES[spec.type] if default is None else default
        out[spec.name] = node.declare_parameter(spec.name, value, descriptor(spec)).value
    node.add_pre_set_parameters_callback(lambda params: _renamed(node, short, params))
    node.add_on_set_parameters_callback(lambda params: _checked(short, params))
    return out


def check_overrides(node: Node) -> None:
    """Refuse an override the built node did not declare and no rig node (nor rclpy) has.

    Raises:
        ParameterError: naming the first such name and the closest declared ones.
    """
    declared = set(node._parameters)  # rclpy has no public list of declared names
    stray = [n for n in unknown_names(_overrides(node)) if n not in declared]
    if not stray:
        return
    short = next((s for s, ros in NODE_NAMES.items() if ros == node.get_name()), None)
    if short is not None:
        resolve_name(short, stray[0])  # raises, naming the closest names and the known ones
    msg = f"unknown parameter {stray[0]!r}{close_matches(stray[0], declared)}"
    raise ParameterError(msg)


def _renamed(node: Node, short: str, params: list[Parameter]) -> list[Parameter]:
    """A set request with aliases under their parameter's name and numbers of its type.

    What cannot be converted is passed on as it is, for rclpy or the checks to refuse.
    """
    table = specs(short)
    out = []
    for p in params:
        try:
            key = resolve_name(short, p.name)
        except ParameterError:
            out.append(p)
            continue
        value = p.value
        if key in ("c1", "c3"):
            key, value = "cn", _cn_with(node, key, value)
        try:
            value = coerce(table[key], value)
        except ParameterError:
            out.append(p if key == p.name else Parameter(key, p.type_, p.value))
            continue
        out.append(Parameter(key, _TYPES[table[key].type], value))
    return out


def _cn_with(node: Node, key: str, value: Any) -> Any:
    """The current ``cn`` with ``c1`` or ``c3`` replaced by ``value`` (if a number)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    cn = list(node.get_parameter("cn").value)
    i = 0 if key == "c1" else 1
    cn += [0.0] * (i + 1 - len(cn))
    cn[i] = float(value)
    return cn


def _checked(short: str, params: list[Parameter]) -> SetParametersResult:
    """Refuse values a descriptor cannot: an open bound, a non-finite number, a choice."""
    table = specs(short)
    try:
        for p in params:
            if p.name in table:
                check(table[p.name], p.value)
    except ParameterError as exc:
        return SetParametersResult(successful=False, reason=str(exc))
    return SetParametersResult(successful=True)


def model_parameters(values: Mapping[str, Any]) -> ModelParameters:
    """The model from the simulator's declared values (by ROS name)."""
    return from_mapping({k: values[k] for k in MODEL_KEYS})


def model_changes(current: ModelParameters, params: list[Parameter]) -> ModelParameters | None:
    """The model parameters after ``params`` are applied, or None if none of them is one.

    Raises :class:`~seesaw_ros.errors.ParameterError` if the result would be invalid.
    """
    changes = {p.name: (list(p.value) if p.name == "cn" else p.value)
               for p in params if p.name in MODEL_KEYS}
    return current.replace(**changes) if changes else None
