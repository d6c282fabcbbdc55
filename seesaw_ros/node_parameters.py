"""The ROS parameters of every rig node: names, aliases, types, ranges and descriptions.

One table serves the nodes (which declare each parameter with a ``ParameterDescriptor``
made from it, so rclpy enforces type, range and read-only, and ``ros2 param describe``
shows them), ``seesaw-rig up --set`` and ``--params-file`` (checked before any node
starts) and the docs. No rclpy here.

Values are converted and checked with :func:`convert`: an integer given for a double
parameter becomes a double (``real_time_factor:=500``), text from a command line is parsed
as the parameter's type. What a ``FloatingPointRange`` cannot say (an open bound, a finite
value, one of a few strings) is checked here too, with an error naming the parameter, the
value and what is allowed.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any, NamedTuple

from seesaw_ros import live
from seesaw_ros.analysis.settings import AnalysisSettings
from seesaw_ros.errors import ParameterError, close_matches
from seesaw_ros.model.options import VARIANTS, SimulatorOptions, parse_state
from seesaw_ros.model.parameters import (
    ALIASES, BOUNDS, KEYS, PRESETS, SCALAR_KEYS, Bound, ModelParameters, alias_text,
    canonical_name, load_parameters,
)

#: The parameter types, by their rclpy names.
TYPES = ("bool", "integer", "double", "string", "double_array", "string_array")


class ParamSpec(NamedTuple):
    """One node parameter.

    Attributes:
        name: the ROS parameter name.
        type: one of :data:`TYPES`.
        default: the value when none is given (None: an unset array).
        description: one line for ``ros2 param describe``.
        low, high: the closed range a descriptor declares (None: unbounded).
        low_open, high_open: the bound itself is excluded (checked by :func:`convert`).
        read_only: a start-up value; rclpy refuses to change it later.
        choices: the allowed strings of a string parameter.
        aliases: other accepted names (``Q`` for ``q``).
        validate: a check of a non-empty value beyond its type (reads a file, parses a
            state), raising :class:`ParameterError`.
    """

    name: str
    type: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    read_only: bool = False
    choices: tuple[str, ...] = ()
    aliases: tuple[str, ...] = ()
    validate: Callable[[Any], object] | None = None

    def allowed(self) -> str:
        """The allowed values in words, e.g. ``> 0``, ``0 < x < 1``, ``one of full, ...``."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        parts = []
        if self.low is not None and math.isfinite(self.low):
            parts.append(f"{'>' if self.low_open else '>='} {_number_text(self.low)}")
        if self.high is not None and math.isfinite(self.high):
            parts.append(f"{'<' if self.high_open else '<='} {_number_text(self.high)}")
        kind = {"integer": "an integer", "double": "a finite number",
                "double_array": "finite numbers"}.get(self.type, f"a {self.type}")
        return " ".join([kind, " and ".join(parts)]).strip()

    def constraints(self) -> str:
        """The descriptor's ``additional_constraints``: what a range cannot say."""
        notes = []
        if self.choices:
            notes.append("one of: " + ", ".join(self.choices))
        elif self.low_open or self.high_open:
            notes.append(self.allowed())
        elif self.type in ("double", "double_array"):
            notes.append("finite")
        if self.aliases:
            notes.append("alias: " + ", ".join(self.aliases))
        return "; ".join(notes)


def _number_text(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e16 else f"{x:g}"


def _model_specs() -> tuple[ParamSpec, ...]:
    defaults = ModelParameters()
    inverse: dict[str, list[str]] = {}
    for alias, key in ALIASES.items():
        inverse.setdefault(key, []).append(alias)
    docs = {
        "eps": "small parameter epsilon = rho d l R1^3 / (2 a0)",
        "beta1": "structural damping of the seesaw, eps*beta1 = b1/(a0 Omega1)",
        "beta2": "absorber damping beta2 = b2/(m Omega1)",
        "q": "absorber tuning Q = Omega2/Omega1",
        "u_min": "wind below which the aerodynamic load is off (quasi-steady floor)",
    }
    specs = []
    for key in SCALAR_KEYS:
        b = BOUNDS[key]
        doc = docs.get(key, f"inertia/gravity coupling {key} (definitions below (2.20))")
        specs.append(ParamSpec(
            key, "double", getattr(defaults, key), f"model: {doc}; default: the preset's",
            low=b.low, high=b.high, low_open=b.low_open, high_open=b.high_open,
            aliases=tuple(inverse.get(key, ()))))
    specs.append(ParamSpec(
        "cn", "double_array", list(defaults.cn),
        "model: odd C_N coefficients [c1, c~3, c~5, ...], c1 < 0; c1:= and c3:= set one",
        aliases=("c1", "c3", *inverse.get("c3", ()))))
    return tuple(specs)


_OPTIONS = SimulatorOptions()
_INF = math.inf

SIMULATOR: tuple[ParamSpec, ...] = (
    ParamSpec("preset", "string", "paper", "model preset the model parameters start from",
              read_only=True, choices=tuple(PRESETS)),
    ParamSpec("params_file", "string", "",
              "YAML/JSON model parameter file read over the preset ('' = none)",
              read_only=True, validate=load_parameters),
    *_model_specs(),
    ParamSpec("variant", "string", "full", "model variant", choices=tuple(VARIANTS)),
    ParamSpec("sample_rate", "double", _OPTIONS.sample_rate, "output samples per tau",
              low=0.0, high=_INF, low_open=True, read_only=True),
    ParamSpec("max_step", "double", _OPTIONS.max_step, "largest RK4 step, tau",
              low=0.0, high=_INF, low_open=True, read_only=True),
    ParamSpec("psi_max", "double", _OPTIONS.psi_max,
              "divergence bound on |psi|: a run beyond it ends 'diverged'",
              low=0.0, high=_INF, low_open=True, read_only=True),
    ParamSpec("batch_size", "integer", 8192, "most samples integrated per state block",
              low=1, high=1_000_000),
    ParamSpec("real_time_factor", "double", 0.0,
              "tau per wall second (0 = as fast as possible, 1 = real time)",
              low=0.0, high=_INF),
    ParamSpec("joint_state_rate", "double", 30.0, "joint_states messages per wall second",
              low=0.0, high=_INF, low_open=True),
    ParamSpec("kick_size", "double", 0.01, "psi' added by the simulator/kick service"),
    ParamSpec("initial", "string", "",
              "initial state, e.g. 'psi=0.1,dpsi=0,w=0,dw=0' (omitted parts are 0)",
              read_only=True, validate=parse_state),
    ParamSpec("min_state_subscribers", "integer", 0,
              "'state' subscribers to wait for before integrating (set by the launcher)",
              low=0, high=1000),
    ParamSpec("min_applied_subscribers", "integer", 0,
              "'wind/applied' subscribers to wait for before integrating (launcher)",
              low=0, high=1000),
)

WIND: tuple[ParamSpec, ...] = (
    ParamSpec("experiment", "string", "", "wind command (JSON) to start with ('' = none)",
              read_only=True),
    ParamSpec("lookahead_wall", "double", 0.5,
              "wall seconds of the simulator's speed the schedule is published ahead",
              low=0.0, high=_INF, low_open=True, read_only=True),
    ParamSpec("lookahead_min", "double", 2.0, "least lookahead of the schedule, tau",
              low=0.0, high=_INF, low_open=True, read_only=True),
    ParamSpec("csv_dir", "string", "",
              "the directory csv paths of commands must name files in ('' = working dir)",
              read_only=True),
)


def _analysis_specs() -> tuple[ParamSpec, ...]:
    from seesaw_ros.analysis.settings import LEAST_INTEGER, POSITIVE

    doc = {
        "settle_tau": "time skipped after a plateau start before amplitudes are fitted, tau",
        "steady_window_tau": "final part of a plateau the steady amplitude is averaged over",
        "min_plateau_tau": "shortest run of constant wind that counts as a plateau, tau",
        "min_fit_cycles": "fewest cycles a growth-rate fit accepts",
        "linear_amplitude_max": "a cycle at or below this amplitude counts as linear",
        "saturation_rate_max": "largest envelope slope of a saturated plateau, 1/tau",
        "amplitude_on": "cycle amplitude that, held persist_cycles, means galloping",
        "amplitude_off": "galloping ends below this envelope (< amplitude_on)",
        "amplitude_quiet": "below this envelope a decayed motion is quiet (< amplitude_off)",
        "envelope_window_tau": "trailing window of the running envelope, tau",
        "slope_window_tau": "trailing window of the envelope slope, tau",
        "rate_on": "envelope slope that counts as growth or decay, 1/tau",
        "persist_cycles": "consecutive cycles a condition must hold before the state moves",
        "jump_log": "ln-amplitude change between cycles that counts as a kick",
        "max_period_tau": "maxima further apart than this make no cycle, tau",
        "psi_bound": "|psi| above this means the run diverged",
    }
    specs = []
    for key, value in AnalysisSettings().to_dict().items():
        if key in LEAST_INTEGER:
            specs.append(ParamSpec(key, "integer", value, doc[key], low=LEAST_INTEGER[key],
                                   high=1_000_000))
        else:
            specs.append(ParamSpec(key, "double", value, doc[key], low=0.0, high=_INF,
                                   low_open=key in POSITIVE))
    specs.append(ParamSpec("identification", "bool", True,
                           "identify modes per plateau and publish analysis/prediction",
                           read_only=True))
    return tuple(specs)


ANALYSIS: tuple[ParamSpec, ...] = _analysis_specs()

RECORDER: tuple[ParamSpec, ...] = (
    ParamSpec("output", "string", "", "bag directory to write (required)", read_only=True),
    ParamSpec("storage", "string", "mcap", "storage format", read_only=True,
              choices=("mcap", "sqlite3")),
    ParamSpec("version", "integer", 9, "rosbag2 metadata version (8: Iron, 9: Jazzy on)",
              low=8, high=9, read_only=True),
    ParamSpec("compression", "string", "", "'' (none) or 'zstd'", read_only=True,
              choices=("", "zstd")),
    ParamSpec("topics", "string_array", None, "topics to record (unset: every rig topic)",
              read_only=True),
    ParamSpec("regex", "string", "", "record only topics matching this regex",
              read_only=True),
    ParamSpec("exclude", "string_array", None, "topics not to record", read_only=True),
    ParamSpec("split_max_bytes", "integer", 0, "start a new file past this size (0 = never)",
              low=0, read_only=True),
    ParamSpec("split_max_duration", "double", 0.0,
              "start a new file past this span, tau (0 = never)", low=0.0, high=_INF,
              read_only=True),
    ParamSpec("overwrite", "bool", False, "replace an existing bag directory",
              read_only=True),
    ParamSpec("command_line", "string", "", "the command that asked for the recording",
              read_only=True),
)

REPLAY: tuple[ParamSpec, ...] = (
    ParamSpec("bag", "string", "", "bag directory or file to play (required)",
              read_only=True),
    ParamSpec("rate", "double", 1.0, "playback speed (0 = as fast as subscribers take it)",
              low=0.0, high=_INF, read_only=True),
    ParamSpec("topics", "string_array", None, "recorded topics to play (unset: all)",
              read_only=True),
    ParamSpec("remap", "string_array", None, "renames 'old:=new' of relative topic names",
              read_only=True),
    ParamSpec("start_offset", "double", 0.0, "tau skipped at the start of the bag",
              low=0.0, high=_INF, read_only=True),
    ParamSpec("loop", "bool", False, "play the bag again and again", read_only=True),
    ParamSpec("wait_for_subscribers", "string_array", None,
              "topics that need min_subscribers before playback starts", read_only=True),
    ParamSpec("min_subscribers", "integer", 1, "subscribers each waited-for topic needs",
              low=0, high=1000, read_only=True),
    ParamSpec("progress", "double", 0.0, "period of the stdout progress lines, wall s "
              "(0 = none)", low=0.0, high=_INF, read_only=True),
)

LIVE_VIEW: tuple[ParamSpec, ...] = (
    ParamSpec("host", "string", "127.0.0.1",
              "address the WebSocket server binds to (0.0.0.0: every interface)",
              read_only=True),
    ParamSpec("port", "integer", 8765, "TCP port of the WebSocket server; 0 picks a free one",
              low=0, high=65535, read_only=True),
    ParamSpec("display_rate", "double", live.DEFAULT_DISPLAY_RATE,
              "state rows shown per tau of sim time", low=1e-3, high=64.0, read_only=True),
    ParamSpec("max_rate", "double", live.DEFAULT_MAX_RATE,
              "most state rows per wall-clock second", low=1.0, high=1e5, read_only=True),
)

#: Every node's parameters, by the node's short name (as in ``launcher.NODES``).
NODE_PARAMETERS: dict[str, tuple[ParamSpec, ...]] = {
    "simulator": SIMULATOR, "wind": WIND, "analysis": ANALYSIS, "recorder": RECORDER,
    "replay": REPLAY, "live_view": LIVE_VIEW,
}
#: The ROS node name of each short name.
NODE_NAMES = {short: f"seesaw_{short}" for short in NODE_PARAMETERS}
#: Parameters rclpy declares in every node itself.
RCLPY_PARAMETERS = ("use_sim_time", "start_type_description_service")


def specs(node: str) -> dict[str, ParamSpec]:
    """The parameters of ``node`` (a short name) by name."""
    try:
        return {s.name: s for s in NODE_PARAMETERS[node]}
    except KeyError:
        msg = f"unknown node {node!r} (known: {', '.join(NODE_PARAMETERS)})"
        raise ParameterError(msg) from None


def accepted_names(node: str) -> dict[str, str]:
    """Every name ``node`` accepts, alias or not, mapped to its parameter's name."""
    out = {}
    for s in NODE_PARAMETERS[node]:
        out[s.name] = s.name
        out.update({a: s.name for a in s.aliases})
    return out


def resolve_name(node: str, name: str) -> str:
    """The parameter name of ``name`` (itself, or the parameter it is an alias of).

    A model alias (``Q``, ``β2``) gives the model field; ``c1``/``c3`` stay as they are
    (they set one element of ``cn``).

    Raises:
        ParameterError: ``node`` has no such parameter; the message names the closest
            names and lists the known ones.
    """
    if node == "simulator" and (name in KEYS or name in ALIASES):
        return canonical_name(name)
    names = accepted_names(node)
    if name in names:
        return names[name]
    own = [s.name for s in NODE_PARAMETERS[node]]
    elsewhere = [n for n, ps in NODE_PARAMETERS.items() if n != node
                 and any(name == s.name for s in ps)]
    where = f"; it is a parameter of the {' and '.join(elsewhere)} node" if elsewhere else ""
    aliases = f"; aliases: {alias_text()}" if node == "simulator" else ""
    msg = (f"unknown parameter {name!r} of the {node} node{close_matches(name, names)}{where} "
           f"(known: {', '.join(own)}{aliases})")
    raise ParameterError(msg)


def _number(spec: ParamSpec, value: Any, what: str) -> float | int:
    if isinstance(value, str):
        text = value.strip()
        try:
            value = int(text, 10) if spec.type == "integer" else float(text)
        except ValueError:
            msg = f"parameter {what!r} = {value!r} is not {spec.allowed()}"
            raise ParameterError(msg) from None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        msg = f"parameter {what!r} = {value!r} is not {spec.allowed()}"
        raise ParameterError(msg)
    if spec.type == "integer":
        if isinstance(value, float):
            if not value.is_integer():
                msg = f"parameter {what!r} = {value!r} is not {spec.allowed()}"
                raise ParameterError(msg)
            value = int(value)
        return value
    return float(value)


def _list(spec: ParamSpec, value: Any) -> list[Any]:
    if isinstance(value, str):
        text = value.strip()
        if text.startswith("["):
            try:
                value = json.loads(text)
            except ValueError:
                msg = f"parameter {spec.name!r} = {text!r} is not a JSON list"
                raise ParameterError(msg) from None
        else:
            value = [v.strip() for v in text.split(",") if v.strip()]
    if not isinstance(value, (list, tuple)):
        msg = f"parameter {spec.name!r} = {value!r} must be a list"
        raise ParameterError(msg)
    return list(value)


def coerce(spec: ParamSpec, value: Any) -> Any:
    """``value`` as the type ``spec`` declares, not yet range-checked.

    Text (from ``--set`` or ``NAME:=VALUE``) is parsed as that type; an integer becomes a
    double for a double parameter, an integral double an integer for an integer one.
    Raises :class:`ParameterError` naming the parameter, the value and the type wanted.
    """
    name = spec.name
    if spec.type == "bool":
        if isinstance(value, str) and value.strip().lower() in ("true", "false"):
            return value.strip().lower() == "true"
        if not isinstance(value, bool):
            msg = f"parameter {name!r} = {value!r} is not true or false"
            raise ParameterError(msg)
        return value
    if spec.type == "string":
        if not isinstance(value, str):
            msg = f"parameter {name!r} = {value!r} is not a string; quote it"
            raise ParameterError(msg)
        return value
    if spec.type == "string_array":
        items = _list(spec, value)
        if not all(isinstance(v, str) for v in items):
            msg = f"parameter {name!r} = {items!r} must be a list of strings"
            raise ParameterError(msg)
        return items
    if spec.type == "double_array":
        element = spec._replace(type="double")
        return [_number(element, v, f"{name}[{i}]") for i, v in enumerate(_list(spec, value))]
    return _number(spec, value, name)


def check(spec: ParamSpec, value: Any) -> Any:
    """``value`` (of the declared type) if it is finite, in range and one of the choices.

    Raises :class:`ParameterError` naming the parameter, the value and what is allowed.
    """
    if spec.type == "string" and spec.choices and value not in spec.choices:
        msg = (f"parameter {spec.name!r} = {value!r} is not "
               f"{spec.allowed()}{close_matches(value, spec.choices)}")
        raise ParameterError(msg)
    if spec.type == "double_array":
        element = spec._replace(type="double")
        return [_checked(element, v, f"{spec.name}[{i}]") for i, v in enumerate(value)]
    if spec.type in ("integer", "double"):
        return _checked(spec, value, spec.name)
    if spec.validate is not None and value:
        spec.validate(value)
    return value


def convert(spec: ParamSpec, value: Any) -> Any:
    """:func:`coerce`, then :func:`check`."""
    return check(spec, coerce(spec, value))


def _checked(spec: ParamSpec, x: float, what: str) -> float:
    if not math.isfinite(x):
        msg = f"parameter {what!r} must be finite, got {x!r}"
        raise ParameterError(msg)
    if not Bound(spec.low, spec.high, spec.low_open, spec.high_open, "").contains(x):
        msg = f"parameter {what!r} = {x!r} is out of range (allowed: {spec.allowed()})"
        raise ParameterError(msg)
    return x


def model_values(values: Mapping[str, Any], base: ModelParameters) -> dict[str, Any]:
    """Model parameters by ROS name (``q``, ``cn``) for ``values`` given by any model name
    or alias (``Q``, ``β2``, ``c3``), resolved over ``base`` as the simulator does.

    Raises :class:`ParameterError` (the model's own message) on a bad name or value.
    """
    from seesaw_ros.model.parameters import from_mapping

    given = {canonical_name(k) for k in values}
    resolved = from_mapping(dict(values), base=base)
    out: dict[str, Any] = {}
    for key in given:
        if key in ("cn", "c1", "c3"):
            out["cn"] = [float(c) for c in resolved.cn]
        else:
            out[key] = float(getattr(resolved, key))
    return out


def node_values(node: str, values: Mapping[str, Any], *,
                base: ModelParameters | None = None) -> dict[str, Any]:
    """``values`` (any accepted names, text or typed) as the node's parameters, converted
    and checked; model names of the simulator resolve over ``base`` (default: the preset
    in ``values``, else 'paper').

    Raises:
        ParameterError: an unknown name (with the closest ones), a name given twice (by
            two aliases), or a bad value.
    """
    table = specs(node)
    out: dict[str, Any] = {}
    model: dict[str, Any] = {}
    seen: dict[str, str] = {}
    for raw, value in values.items():
        key = resolve_name(node, raw)
        if key in seen:
            msg = (f"parameter {raw!r}: {key!r} is already set by {seen[key]!r}; "
                   "give each parameter once")
            raise ParameterError(msg)
        seen[key] = raw
        if node == "simulator" and key in KEYS:
            model[raw] = value
        else:
            out[key] = convert(table[key], value)
    if model:
        out.update(model_values(model, model_base(out) if base is None else base))
    return out


def model_base(values: Mapping[str, Any]) -> ModelParameters:
    """The model the simulator starts from: ``values``' preset, then its params_file."""
    from seesaw_ros.model.parameters import preset

    base = preset(str(values.get("preset") or "paper"))
    if values.get("params_file"):
        base = load_parameters(str(values["params_file"]), base=base)
    return base


def unknown_names(names: Iterable[str]) -> list[str]:
    """Of ``names``, those no rig node accepts (nor rclpy itself)."""
    known = {n for node in NODE_PARAMETERS for n in accepted_names(node)}
    known |= {*KEYS, *ALIASES, *RCLPY_PARAMETERS}
    return [n for n in names if n not in known and not n.startswith("qos_overrides.")]


def _cell(value: Any) -> str:
    if value is None:
        return "unset"
    text = json.dumps(value, ensure_ascii=False) if isinstance(value, (str, list)) else repr(value)
    return "`" + text + "`"


def markdown() -> str:
    """``msgs_docs/parameters.md``: every node's parameters as tables, from this module."""
    out = [
        "# Node parameters",
        "",
        "Generated from `seesaw_ros/node_parameters.py` by "
        "`python -m seesaw_ros.node_parameters > msgs_docs/parameters.md`; "
        "`tests/core/test_node_parameters.py` checks that it is current.",
        "",
        "Every parameter is declared with a `ParameterDescriptor` (`ros2 param describe` shows "
        "it): rclpy enforces its type, its range and read-only (a start-up value). An integer "
        "given for a double is taken as a double, aliases name their parameter (`-p Q:=1.3`, "
        "`ros2 param set ... Q 1.3`, `seesaw-rig up --set Q:=1.3`), and a name no rig node "
        "has stops the node (and `up`, before any node starts) with an error naming the "
        "closest ones. A range `> 0` is declared as `[0, inf]`; the bound itself, "
        "non-finite numbers and strings outside their choices are refused by the node's "
        "own check (`additional_constraints` says which). The simulator's model parameters "
        "default to its `preset` (plus `params_file`) and take the model aliases "
        f"({alias_text()}); `c1` and `c3` set one element of `cn`.",
    ]
    for short, table in NODE_PARAMETERS.items():
        out += ["", f"## `{NODE_NAMES[short]}`", "",
                "| name | type | default | allowed | start-up only | meaning |",
                "|---|---|---|---|---|---|"]
        for s in table:
            allowed = s.allowed() if s.type in ("integer", "double") or s.choices else ""
            name = f"`{s.name}`" + (" (" + ", ".join(f"`{a}`" for a in s.aliases) + ")"
                                    if s.aliases else "")
            out.append(f"| {name} | {s.type} | {_cell(s.default)} | {allowed} | "
                       f"{'yes' if s.read_only else ''} | {s.description.replace('|', '&#124;')} |")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
