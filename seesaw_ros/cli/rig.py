"""``seesaw-rig up``, ``wind`` and ``status``: run a rig and talk to it."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from seesaw_ros.cli.discovery import add_network_options, network_options
from seesaw_ros.cli.options import (
    check_bag_output, finite_float, non_negative_float, number, positive_float, ros_namespace,
    timeout_seconds, turbulence_option, writable_location,
)
from seesaw_ros.errors import ParameterError, SeesawError, WindSpecError, close_matches
from seesaw_ros.launcher import (
    DEFAULT_NODES, NODES, Rig, StopSignals, rig_environment, supervise, use_rig_environment,
)
from seesaw_ros.model.parameters import ALIASES, KEYS, PRESETS, alias_text, parse_overrides
from seesaw_ros.node_parameters import (
    NODE_NAMES, NODE_PARAMETERS, RCLPY_PARAMETERS, accepted_names, node_values, resolve_name,
    unknown_names,
)
from seesaw_ros.network import NetworkOptions
from seesaw_ros.textfile import read_text_file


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
                    help="a node parameter, e.g. Q:=1.022 or real_time_factor:=500 (the "
                         "simulator's and the model's, or one of another node started here; "
                         "NAME=VALUE works too)")
    up.add_argument("--experiment", metavar="JSON", help="wind command to start with")
    up.add_argument("--record", metavar="DIR", help="also record every rig topic to a bag")
    add_network_options(up)
    up.add_argument("--log-dir", help="write node output to DIR/<node>.log")
    up.add_argument("--foxglove", action="store_true",
                    help="also stream the rig to the Foxglove app (live_view node; WebSocket "
                         "on 127.0.0.1 unless --network)")
    up.add_argument("--port", type=number(low=0, high=65535, integer=True), default=None,
                    help="port of the --foxglove WebSocket server (default: 8765; 0: any free "
                         "one, logged by the live_view node)")
    up.set_defaults(func=cmd_up)

    wind = sub.add_parser("wind", help="send a wind experiment to a running rig")
    wind.add_argument("--namespace", default="/", type=ros_namespace)
    wind.add_argument("--wait", action="store_true", help="wait for the end, showing progress")
    wind.add_argument("--timeout", type=timeout_seconds, default=3600.0,
                      help="seconds to wait at most")
    wind.add_argument("--name", default="", help="experiment name")
    wind.add_argument("--kick", type=finite_float, default=0.0,
                      help="psi' kick at each level start")
    wind.add_argument("--turbulence", type=turbulence_option, metavar="SPEC",
                      help="seeded gusts: intensity=0.05,time_scale=10,seed=1 (or "
                           "length_scale=, model=white, buffeting.intensity=; or JSON)")
    add_network_options(wind)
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
    st.add_argument("--json", action="store_true", help="print the report as one JSON object")
    st.add_argument("--follow", action="store_true",
                    help="keep updating it (redrawn in place on a terminal, appended "
                         "otherwise; JSON lines with --json) until Ctrl-C")
    st.add_argument("--interval", type=positive_float, default=1.0,
                    help="seconds between updates with --follow (default 1)")
    add_network_options(st)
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


def set_parameters(overrides: list[str], *, nodes: Sequence[str] = ("simulator",),
                   preset_name: str | None = None) -> dict[str, dict[str, object]]:
    """Each node's ROS parameters for ``up --set`` items, typed and checked.

    A name (or alias: ``Q:=1.022`` or ``q=1.022``, as ``theory --set`` takes them) goes to
    the simulator if it has it, else to the one other node of ``nodes`` that has it;
    ``c1``/``c3`` become the ``cn`` list. Raises :class:`ParameterError` naming an unknown
    name (with the closest ones) or a bad value, before any node starts.
    """
    given: dict[str, dict[str, object]] = {n: {} for n in nodes}
    if preset_name:
        given.setdefault("simulator", {})["preset"] = preset_name
    for key, text in parse_overrides(overrides).items():
        owners = [n for n in nodes if accepts(n, key)]
        if not owners:
            pool = [name for n in nodes for name in accepted_names(n)]
            if "simulator" in nodes:
                pool += [*KEYS, *ALIASES]
            listing = "; ".join(f"{n}: {', '.join(s.name for s in NODE_PARAMETERS[n])}"
                                for n in nodes)
            aliases = f"; model aliases: {alias_text()}" if "simulator" in nodes else ""
            other = [n for n in NODE_PARAMETERS if n not in nodes and accepts(n, key)]
            hint = (f"; it is a parameter of the {' and '.join(other)} node, not started "
                    "here" if other else "")
            msg = (f"--set {key}: unknown parameter {key!r}{close_matches(key, pool)}{hint} "
                   f"(parameters of the nodes started: {listing}{aliases})")
            raise ParameterError(msg)
        if key == "preset" and preset_name:
            msg = f"--set preset:={text}: the preset is already set by --preset; give one"
            raise ParameterError(msg)
        given[owners[0]][key] = text
    out = {}
    for node, values in given.items():
        try:
            out[node] = node_values(node, values)
        except ParameterError as exc:
            msg = f"--set: {exc}"
            raise ParameterError(msg) from None
    return {n: v for n, v in out.items() if v}


def accepts(node: str, name: str) -> bool:
    """True if ``node`` has a parameter ``name`` (or one it is an alias of)."""
    try:
        resolve_name(node, name)
    except ParameterError:
        return False
    return True


def simulator_parameters(overrides: list[str], *, preset_name: str | None = None
                         ) -> dict[str, object]:
    """The simulator's ROS parameters for ``up --set`` items (see :func:`set_parameters`)."""
    return set_parameters(overrides, preset_name=preset_name).get("simulator", {})


def up_parameters(args: argparse.Namespace) -> dict[str, dict[str, object]]:
    """Per-node parameters of ``up``, every one checked before a node starts."""
    nodes = [*args.nodes, *(["recorder"] if args.record is not None else [])]
    parameters = set_parameters(args.sim_params, nodes=[n for n in NODES if n in nodes],
                                preset_name=args.preset)
    if args.experiment is not None:
        from seesaw_ros.wind.commands import parse_command

        try:
            parse_command(args.experiment)
        except WindSpecError as exc:
            msg = f"--experiment: {exc}"
            raise WindSpecError(msg) from None
        parameters.setdefault("wind", {})["experiment"] = args.experiment
    return parameters


def check_ros_params_file(path: str) -> None:
    """A ROS ``--params-file``: a readable YAML mapping of node names to ``ros__parameters``,
    whose names and values the rig's nodes accept (``/**`` entries: any rig node's)."""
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
    by_name = {ros: short for short, ros in NODE_NAMES.items()}
    for entry, body in data.items():
        names = [k for k in body["ros__parameters"] if k not in RCLPY_PARAMETERS
                 and not str(k).startswith("qos_overrides.")]
        node = by_name.get(str(entry).rstrip("/").rsplit("/", 1)[-1])
        try:
            if node is not None:
                node_values(node, {k: body["ros__parameters"][k] for k in names})
            elif "*" in str(entry):
                unknown = unknown_names(names)
                if unknown:
                    pool = {n for s in NODE_PARAMETERS.values() for p in s for n in (p.name,)}
                    msg = (f"unknown parameter {unknown[0]!r}"
                           f"{close_matches(unknown[0], pool)}: no rig node has it")
                    raise ParameterError(msg)
        except ParameterError as exc:
            msg = f"--params-file {path!r}, {entry}: {exc}"
            raise ParameterError(msg) from None


def parameter_echo(rig: Rig) -> str:
    """The parameters ``up`` gave each node, one compact line per node."""
    lines = []
    for name in rig.procs:
        given = rig.node_parameters.get(name) or {}
        text = " ".join(f"{k}={_short(v)}" for k, v in given.items()) or "defaults"
        lines.append(f"  {name}: {text}")
    extra = f" (and --params-file {rig.params_file})" if rig.params_file else ""
    return "parameters" + extra + ":\n" + "\n".join(lines)


def _short(value: object, width: int = 60) -> str:
    text = json.dumps(value, ensure_ascii=False) if isinstance(value, (list, str)) else str(value)
    return text if len(text) <= width else text[:width - 3] + "..."


def cmd_up(args: argparse.Namespace) -> int:
    """Run the rig in the foreground until SIGINT (Ctrl-C), SIGTERM or SIGHUP."""
    nodes = list(args.nodes)
    parameters = up_parameters(args)
    if args.record is not None:
        check_bag_output(args.record, what="--record", overwrite=False)
        nodes.append("recorder")
        parameters.setdefault("recorder", {})["output"] = args.record
    if args.port is not None and not args.foxglove:
        msg = f"--port {args.port}: it is the port of the Foxglove server; give --foxglove too"
        raise ParameterError(msg)
    if args.foxglove:
        if "live_view" not in nodes:
            nodes.append("live_view")
        args.port = 8765 if args.port is None else args.port
        parameters.setdefault("live_view", {}).update(
            {"host": "0.0.0.0" if args.network else "127.0.0.1", "port": args.port})
    if args.log_dir is not None:
        writable_location(args.log_dir, what="--log-dir", create=True, directory=True)
    if args.params_file:
        check_ros_params_file(args.params_file)
    network = network_options(args)
    rig = Rig(nodes=nodes, namespace=args.namespace, network=network,
              params_file=args.params_file, parameters=parameters, log_dir=args.log_dir)
    env = rig_environment(network=network)
    how = network.describe() if isinstance(network, NetworkOptions) else "LOCALHOST"
    code = 0
    dead: dict[str, int] = {}
    with StopSignals() as stop:
        try:
            rig.start()
            print(f"rig up in namespace {rig.namespace} (ROS_DOMAIN_ID="
                  f"{env.get('ROS_DOMAIN_ID', '0')}, discovery "
                  f"{how}): "
                  + ", ".join(f"{n}[{p.pid}]" for n, p in rig.procs.items()), flush=True)
            print(parameter_echo(rig), flush=True)
            if args.foxglove:
                host = parameters["live_view"]["host"]
                print(f"Foxglove: open ws://{host}:{args.port} in the Foxglove app "
                      "(layout: seesaw_ros/foxglove_layout.json)", flush=True)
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
    if args.turbulence is not None:
        profile["turbulence"] = args.turbulence
    return {"action": "start", "name": args.name, "profile": profile}


def cmd_wind(args: argparse.Namespace) -> int:
    """Send a wind command; with --wait follow it to the end."""
    use_rig_environment(network=network_options(args))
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
    """Print the running rig's nodes, wind, amplitude, state and last events."""
    use_rig_environment(network=network_options(args))
    from seesaw_ros.cli.status import follow, format_report, gather
    from seesaw_ros.nodes.client import RigClient

    ns = "/" + args.namespace.strip("/")
    with RigClient(args.namespace, name="seesaw_rig_status") as client:
        if args.follow:
            with StopSignals() as stop:
                follow(client, ns, interval=args.interval, timeout=args.timeout,
                       as_json=args.json, stop=stop)
            return 0
        report = gather(client, ns, args.timeout)
    print(json.dumps(report) if args.json else "\n".join(format_report(report)))
    return 0 if report["nodes"] else 1
