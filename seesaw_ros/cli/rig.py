"""``seesaw-rig up``, ``wind`` and ``status``: run a rig and talk to it."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

from seesaw_ros.launcher import (
    DEFAULT_NODES, NODES, Rig, StopSignals, rig_environment, supervise,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-commands."""
    up = sub.add_parser("up", help="start the rig's nodes as separate processes")
    up.add_argument("--nodes", default=",".join(DEFAULT_NODES),
                    help=f"comma list of nodes (from {', '.join(NODES)}; default: %(default)s)")
    up.add_argument("--namespace", default="/", help="ROS namespace, e.g. rig1")
    up.add_argument("--preset", help="model preset for the simulator")
    up.add_argument("--params-file", help="ROS --params-file passed to every node")
    up.add_argument("--set", dest="sim_params", action="append", default=[],
                    metavar="NAME:=VALUE", help="a simulator ROS parameter, e.g. q:=1.022")
    up.add_argument("--experiment", metavar="JSON", help="wind command to start with")
    up.add_argument("--record", metavar="DIR", help="also record every rig topic to a bag")
    up.add_argument("--network", action="store_true",
                    help="allow DDS discovery beyond localhost (default: localhost only)")
    up.add_argument("--log-dir", help="write node output to DIR/<node>.log")
    up.set_defaults(func=cmd_up)

    wind = sub.add_parser("wind", help="send a wind experiment to a running rig")
    wind.add_argument("--namespace", default="/")
    wind.add_argument("--wait", action="store_true", help="wait for the end, showing progress")
    wind.add_argument("--timeout", type=float, default=3600.0, help="seconds to wait at most")
    wind.add_argument("--name", default="", help="experiment name")
    wind.add_argument("--kick", type=float, default=0.0, help="psi' kick at each level start")
    kinds = wind.add_subparsers(dest="profile", required=True, metavar="PROFILE")
    c = kinds.add_parser("constant", help="hold U")
    c.add_argument("u", type=float)
    r = kinds.add_parser("ramp", help="linear ramp U0 -> U1")
    r.add_argument("u0", type=float)
    r.add_argument("u1", type=float)
    r.add_argument("--duration", type=float, required=True, help="tau")
    for kind in ("staircase", "sweep"):
        s = kinds.add_parser(kind, help="levels with a dwell" if kind == "staircase"
                             else "up-then-down staircase")
        s.add_argument("start" if kind == "staircase" else "u_lo", type=float)
        s.add_argument("stop" if kind == "staircase" else "u_hi", type=float)
        s.add_argument("--step", type=float, required=True)
        s.add_argument("--dwell", type=float, required=True, help="tau per level")
        s.add_argument("--transition", type=float, default=0.0, help="ramp tau between levels")
    kinds.add_parser("stop", help="stop the running experiment, holding the wind")
    wind.set_defaults(func=cmd_wind)

    st = sub.add_parser("status", help="show a running rig's nodes, wind, amplitude and state")
    st.add_argument("--namespace", default="/")
    st.add_argument("--timeout", type=float, default=3.0)
    st.add_argument("--json", action="store_true")
    st.set_defaults(func=cmd_status)


def _sim_parameters(args: argparse.Namespace) -> dict[str, object]:
    params: dict[str, object] = {}
    if args.preset:
        params["preset"] = args.preset
    for item in args.sim_params:
        key, sep, value = item.partition(":=")
        if not sep:
            key, sep, value = item.partition("=")
        params[key.strip()] = value.strip()
    return params


def cmd_up(args: argparse.Namespace) -> int:
    """Run the rig in the foreground until SIGINT (Ctrl-C), SIGTERM or SIGHUP."""
    nodes = [n.strip() for n in args.nodes.split(",") if n.strip()]
    parameters: dict[str, dict[str, object]] = {"simulator": _sim_parameters(args)}
    if args.experiment:
        parameters["wind"] = {"experiment": args.experiment}
    if args.record:
        nodes.append("recorder")
        parameters["recorder"] = {"output": args.record}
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
        start = len(client.progress)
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
            client.wait_finished(timeout=args.timeout, on_progress=show, start=start)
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
