"""``seesaw-rig up``, ``wind`` and ``status``: run a rig and talk to it."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from typing import Any, cast

from seesaw_ros.cli.options import (
    check_bag_output, finite_float, non_negative_float, number, positive_float, ros_namespace,
    timeout_seconds, writable_location,
)
from seesaw_ros.errors import ParameterError, SeesawError, WindSpecError
from seesaw_ros.launcher import (
    DEFAULT_NODES, NODES, Rig, StopSignals, rig_environment, supervise,
)
from seesaw_ros.model.equations import VARIANTS
from seesaw_ros.model.parameters import (
    PRESETS, canonical_name, from_mapping, load_parameters, parse_overrides, preset,
)
from seesaw_ros.model.simulator import SimulatorOptions, parse_state
from seesaw_ros.textfile import read_text_file


def _choice(*allowed: str) -> Callable[[str], str]:
    def parse(text: str) -> str:
        if text not in allowed:
            msg = f"{text!r} is not one of {', '.join(allowed)}"
            raise ParameterError(msg)
        return text
    return parse


def _checked(check: Callable[[str], object]) -> Callable[[str], str]:
    def parse(text: str) -> str:
        check(text)
        return text
    return parse


#: The simulator node's ROS parameters other than the model's, each with the parser that
#: turns a ``--set NAME:=VALUE`` text into the value of the type the node declares (a
#: double for ``real_time_factor:=500``), checked as the node checks it.
SIMULATOR_PARAMETERS: dict[str, Callable[[str], object]] = {
    "preset": _choice(*PRESETS),
    "variant": _choice(*VARIANTS),
    "params_file": _checked(load_parameters),
    "initial": _checked(parse_state),
    "sample_rate": positive_float,
    "max_step": positive_float,
    "psi_max": positive_float,
    "batch_size": number(low=1, high=1_000_000, integer=True),
    "real_time_factor": non_negative_float,
    "joint_state_rate": positive_float,
    "kick_size": finite_float,
    "min_state_subscribers": number(low=0, high=1000, integer=True),
    "min_applied_subscribers": number(low=0, high=1000, integer=True),
}


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-commands."""
    up = sub.add_parser("up", help="start the rig's nodes as separate processes")
    up.add_argument("--nodes", default=",".join(DEFAULT_NODES), type=node_list,
                    help=f"comma list of nodes (from {', '.join(NODES)}; default: %(default)s)")
    up.add_argument("--namespace", default="/", type=ros_namespace,
                    help="ROS namespace, e.g. rig1")
    up.add_argument("--preset", choices=sorted(PRESETS), help="model preset for the simulator")
    up.add_argument("--params-file", help="ROS --params-file passed to every node")
    up.add_argument("--set", dest="sim_params", action="append", default=[],
                    metavar="NAME:=VALUE",
                    help="a simulator parameter, e.g. Q:=1.022 or real_time_factor:=500 "
                         f"(names: {', '.join(SIMULATOR_PARAMETERS)}, and the model's)")
    up.add_argument("--experiment", metavar="JSON", help="wind command to start with")
    up.add_argument("--record", metavar="DIR", help="also record every rig topic to a bag")
    up.add_argument("--network", action="store_true",
                    help="allow DDS discovery beyond localhost (default: localhost only)")
    up.add_argument("--log-dir", help="write node output to DIR/<node>.log")
    up.set_defaults(func=cmd_up)

    wind = sub.add_parser("wind", help="send a wind experiment to a running rig")
    wind.add_argument("--namespace", default="/", type=ros_namespace)
    wind.add_argument("--wait", action="store_true", help="wait for the end, showing progress")
    wind.add_argument("--timeout", type=timeout_seconds, default=3600.0,
                      help="seconds to wait at most")
    wind.add_argument("--name", default="", help="experiment name")
    wind.add_argument("--kick", type=finite_float, default=0.0,
                      help="psi' kick at each level start")
    kinds = wind.add_subparsers(dest="profile", required=True, metavar="PROFILE")
    c = kinds.add_parser("constant", help="hold U")
    c.add_argument("u", type=finite_float)
    r = kinds.add_parser("ramp", help="linear ramp U0 -> U1")
    r.add_argument("u0", type=finite_float)
    r.add_argument("u1", type=finite_float)
    r.add_argument("--duration", type=positive_float, required=True, help="tau")
    for kind in ("staircase", "sweep"):
        s = kinds.add_parser(kind, help="levels with a dwell" if kind == "staircase"
                             else "up-then-down staircase")
        s.add_argument("start" if kind == "staircase" else "u_lo", type=finite_float)
        s.add_argument("stop" if kind == "staircase" else "u_hi", type=finite_float)
        s.add_argument("--step", type=positive_float, required=True)
        s.add_argument("--dwell", type=positive_float, required=True, help="tau per level")
        s.add_argument("--transition", type=non_negative_float, default=0.0,
                       help="ramp tau between levels")
    kinds.add_parser("stop", help="stop the running experiment, holding the wind")
    wind.set_defaults(func=cmd_wind)

    st = sub.add_parser("status", help="show a running rig's nodes, wind, amplitude and state")
    st.add_argument("--namespace", default="/", type=ros_namespace)
    st.add_argument("--timeout", type=timeout_seconds, default=3.0)
    st.add_argument("--json", action="store_true")
    st.set_defaults(func=cmd_status)


def node_list(text: str) -> list[str]:
    """An argparse type: a non-empty comma list of known node names."""
    nodes = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in nodes if n not in NODES]
    if not nodes or unknown:
        got = f"unknown node(s) {', '.join(map(repr, unknown))}" if unknown else f"{text!r}"
        msg = f"{got}: give a comma list of nodes from {', '.join(NODES)}"
        raise argparse.ArgumentTypeError(msg)
    return nodes


def simulator_parameters(overrides: list[str], *, preset_name: str | None = None
                         ) -> dict[str, object]:
    """The simulator's ROS parameters for ``up --set`` items, typed and checked.

    Model names and aliases are those of ``theory --set`` (``Q:=1.022`` or ``q=1.022``);
    ``c1``/``c3`` become the ``cn`` list. Raises :class:`ParameterError` naming an unknown
    name (with the known ones) or a bad value, before any node starts.
    """
    model: dict[str, str] = {}
    params: dict[str, object] = {"preset": preset_name} if preset_name else {}
    for key, text in parse_overrides(overrides).items():
        if key == "preset" and preset_name:
            msg = f"--set preset:={text}: the preset is already set by --preset; give one"
            raise ParameterError(msg)
        parse = SIMULATOR_PARAMETERS.get(key)
        if parse is None:
            try:
                canonical_name(key)
            except ParameterError as exc:
                msg = f"--set {key}: {exc}; simulator settings: {', '.join(SIMULATOR_PARAMETERS)}"
                raise ParameterError(msg) from None
            model[key] = text
            continue
        try:
            params[key] = parse(text)
        except (argparse.ArgumentTypeError, ValueError) as exc:
            msg = f"--set {key}:={text}: {exc}"
            raise ParameterError(msg) from None
    SimulatorOptions(**{k: cast(Any, params[k]) for k in ("sample_rate", "max_step", "psi_max")
                        if k in params})
    # The node's base: the preset, then the params file over it.
    base = preset(str(params.get("preset", "paper")))
    if params.get("params_file"):
        base = load_parameters(str(params["params_file"]), base=base)
    resolved = from_mapping(model, base=base)
    for key in {canonical_name(k) for k in model}:
        if key in ("cn", "c1", "c3"):
            params["cn"] = [float(c) for c in resolved.cn]
        else:
            params[key] = float(getattr(resolved, key))
    return params


def up_parameters(args: argparse.Namespace) -> dict[str, dict[str, object]]:
    """Per-node parameters of ``up``, every one checked before a node starts."""
    parameters: dict[str, dict[str, object]] = {
        "simulator": simulator_parameters(args.sim_params, preset_name=args.preset)}
    if args.experiment is not None:
        from seesaw_ros.wind.commands import parse_command

        try:
            parse_command(args.experiment)
        except WindSpecError as exc:
            msg = f"--experiment: {exc}"
            raise WindSpecError(msg) from None
        parameters["wind"] = {"experiment": args.experiment}
    return parameters


def check_ros_params_file(path: str) -> None:
    """A ROS ``--params-file``: a readable YAML mapping of node names to ``ros__parameters``."""
    import yaml

    text = read_text_file(path, what="--params-file", error=SeesawError)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        msg = f"--params-file {path!r} is not valid YAML: {' '.join(str(exc).split())}"
        raise SeesawError(msg) from None
    ok = isinstance(data, dict) and all(
        isinstance(v, dict) and isinstance(v.get("ros__parameters"), dict)
        for v in data.values())
    if not ok:
        msg = (f"--params-file {path!r} is not a ROS parameter file; it needs "
               "'<node name or /**>: {ros__parameters: {name: value}}' entries")
        raise SeesawError(msg)


def cmd_up(args: argparse.Namespace) -> int:
    """Run the rig in the foreground until SIGINT (Ctrl-C), SIGTERM or SIGHUP."""
    nodes = list(args.nodes)
    parameters = up_parameters(args)
    if args.record is not None:
        check_bag_output(args.record, what="--record", overwrite=False)
        nodes.append("recorder")
        parameters["recorder"] = {"output": args.record}
    if args.log_dir is not None:
        writable_location(args.log_dir, what="--log-dir", create=True, directory=True)
    if args.params_file:
        check_ros_params_file(args.params_file)
    rig = Rig(nodes=nodes, namespace=args.namespace, network=args.network,
              params_file=args.params_file, parameters=parameters, log_dir=args.log_dir)
    env = rig_environment(network=args.network)
    code = 0
    dead: dict[str, int] = {}
    with StopSignals() as stop:
        try:
            rig.start()
            print(f"rig up in namespace {rig.namespace} (ROS_DOMAIN_ID="
                  f"{env.get('ROS_DOMAIN_ID', '0')}, discovery "
                  f"{env['ROS_AUTOMATIC_DISCOVERY_RANGE']}): "
                  + ", ".join(f"{n}[{p.pid}]" for n, p in rig.procs.items()), flush=True)
            dead = supervise(rig, stop, poll=0.2)
            if dead:
                print("node(s) exited:\n  " + (rig.describe_exits(dead) or ", ".join(
                    f"{n} ({c})" for n, c in dead.items())).replace("\n", "\n  "),
                    file=sys.stderr, flush=True)
                code = 1
        finally:
            codes = rig.stop()
    print("rig down: " + ", ".join(f"{n} exit {c}" for n, c in codes.items()), flush=True)
    failed = rig.describe_exits({n: c for n, c in codes.items() if n not in dead})
    if failed:
        print(failed, file=sys.stderr, flush=True)
    return code


def wind_command(args: argparse.Namespace) -> dict:
    """The JSON wind command the ``wind`` arguments describe."""
    if args.profile == "stop":
        return {"action": "stop", "name": args.name}
    profile: dict[str, object] = {"type": args.profile}
    if args.profile == "constant":
        profile["u"] = args.u
    elif args.profile == "ramp":
        profile.update(u0=args.u0, u1=args.u1, duration=args.duration)
    elif args.profile == "staircase":
        profile.update(u_start=args.start, u_stop=args.stop, step=args.step, dwell=args.dwell,
                       transition=args.transition)
    else:
        profile.update(u_lo=args.u_lo, u_hi=args.u_hi, step=args.step, dwell=args.dwell,
                       transition=args.transition)
    if args.kick:
        profile["kick"] = args.kick
    return {"action": "start", "name": args.name, "profile": profile}


def cmd_wind(args: argparse.Namespace) -> int:
    """Send a wind command; with --wait follow it to the end."""
    os.environ.update(rig_environment())
    from seesaw_ros.nodes.client import RigClient

    with RigClient(args.namespace) as client:
        answer = client.send(wind_command(args))
        if not answer.get("accepted"):
            print(f"rejected: {answer.get('reason')}", file=sys.stderr)
            return 2
        print(f"accepted: {answer.get('summary')} (tau = {answer.get('t'):g})", flush=True)
        if args.wait and args.profile != "stop":
            def show(ev: dict) -> None:
                if ev.get("event") == "level":
                    print(f"  level {ev['index'] + 1}/{ev['levels']}: U = {ev['u']:g} "
                          f"({ev['leg']}) at tau = {ev['t']:g}", flush=True)
                elif ev.get("event") != "started":
                    print(f"  {ev['event']} at tau = {ev['t']:g}", flush=True)
            client.wait_finished(timeout=args.timeout, on_progress=show,
                                 command_id=answer["id"])
    return 0


def cmd_status(args: argparse.Namespace) -> int:
    """Print the running rig's nodes, wind, amplitude and state."""
    os.environ.update(rig_environment())
    from seesaw_ros.nodes.client import RigClient

    with RigClient(args.namespace, name="seesaw_rig_status") as client:
        ns = "/" + args.namespace.strip("/")

        def rig_nodes() -> list[str]:
            return sorted(f"{a.rstrip('/')}/{b}" for a, b in client.node_names()
                          if a == ns and not b.startswith("seesaw_rig_"))

        # Data first, then a graph that has stopped growing for half a second: discovery
        # of the node list can trail the latched status messages.
        deadline = time.monotonic() + args.timeout
        client.spin_until(lambda: client.sim_status is not None and client.estimate is not None,
                          args.timeout)
        seen, stable_since = rig_nodes(), time.monotonic()
        while time.monotonic() < deadline and time.monotonic() - stable_since < 0.5:
            client.spin_until(lambda: False, 0.1)
            now = rig_nodes()
            if now != seen:
                seen, stable_since = now, time.monotonic()
        nodes = seen
        report = {"namespace": ns, "nodes": nodes, "simulator": client.sim_status,
                  "analysis": client.estimate,
                  "events": client.events[-5:]}
    if args.json:
        print(json.dumps(report))
        return 0 if nodes else 1
    if not nodes:
        print(f"no rig nodes found in namespace {ns}")
        return 1
    print(f"rig {ns}: nodes {', '.join(nodes)}")
    sim = report["simulator"]
    if sim:
        print(f"  simulator: {sim['state']}, tau = {sim['t']:.6g}, U = {sim['u']:.6g}, "
              f"variant {sim['variant']}")
    est = report["analysis"]
    if est:
        from seesaw_ros.analysis import OnsetState

        print(f"  analysis: amplitude {est['amplitude']:.4g}, frequency {est['frequency']:.5g}, "
              f"growth rate {est['growth_rate']:.3g}, state "
              f"{list(OnsetState)[int(est['state'])].value}")
    for ev in report["events"]:
        print(f"  event: {ev}")
    return 0
