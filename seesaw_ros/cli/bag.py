"""``seesaw-rig record``, ``replay`` and ``bag info|export|recover``."""

from __future__ import annotations

import argparse
import subprocess
import sys

from seesaw_ros.bag import bag_info, export_state, export_topic, open_bag, recover_bag
from seesaw_ros.errors import BagError
from seesaw_ros.launcher import node_command, rig_environment


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-commands."""
    rec = sub.add_parser("record", help="record the rig's topics to a bag (foreground)")
    rec.add_argument("output", help="bag directory to create")
    rec.add_argument("--namespace", default="/", help="namespace of the rig to record")
    rec.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    rec.add_argument("--version", type=int, choices=(8, 9), default=9,
                     help="rosbag2 metadata version (default: %(default)s)")
    rec.add_argument("--compression", choices=("", "zstd"), default="")
    rec.add_argument("--topics", nargs="+", help="rig topics to record (default: all)")
    rec.add_argument("--regex", default="", help="record only topics matching this regex")
    rec.add_argument("--exclude", nargs="+", default=[], help="rig topics not to record")
    rec.add_argument("--split-max-bytes", type=int, default=0, help="0: no split")
    rec.add_argument("--split-max-duration", type=float, default=0.0,
                     help="tau of sim time per file; 0: no split")
    rec.add_argument("--overwrite", action="store_true", help="replace an existing bag")
    rec.add_argument("--network", action="store_true",
                     help="allow DDS discovery beyond localhost")
    rec.set_defaults(func=cmd_record)

    rep = sub.add_parser("replay", help="play a bag back onto the graph, with /clock")
    rep.add_argument("bag")
    rep.add_argument("--namespace", default="/", help="namespace to replay into")
    rep.add_argument("--rate", type=float, default=1.0, help="speed factor; 0: as fast as possible")
    rep.add_argument("--topics", nargs="+", help="recorded topics to replay (default: all)")
    rep.add_argument("--remap", nargs="+", default=[], metavar="OLD:=NEW")
    rep.add_argument("--start-offset", type=float, default=0.0, help="tau to skip at the start")
    rep.add_argument("--loop", action="store_true")
    rep.add_argument("--network", action="store_true")
    rep.set_defaults(func=cmd_replay)

    bag = sub.add_parser("bag", help="inspect, export and recover bags")
    kinds = bag.add_subparsers(dest="bag_command", required=True, metavar="ACTION")
    info = kinds.add_parser("info", help="topics, counts, time range, custom metadata")
    info.add_argument("bag")
    info.set_defaults(func=cmd_info)
    exp = kinds.add_parser("export", help="write one topic to CSV or NPZ")
    exp.add_argument("bag")
    exp.add_argument("--topic", required=True,
                     help="topic, recorded name or relative to the recording namespace")
    exp.add_argument("--format", choices=("csv", "npz"), default="csv")
    exp.add_argument("--out", required=True)
    exp.set_defaults(func=cmd_export)
    rcv = kinds.add_parser("recover", help="salvage a bag left by a killed recorder")
    rcv.add_argument("broken")
    rcv.add_argument("out")
    rcv.add_argument("--overwrite", action="store_true")
    rcv.set_defaults(func=cmd_recover)


def _run(cmd: list[str], *, network: bool) -> int:
    proc = subprocess.Popen(cmd, env=rig_environment(network=network))
    try:
        return proc.wait()
    except KeyboardInterrupt:
        # The child got the terminal's SIGINT too; let it finish the bag.
        return proc.wait()


def cmd_record(args: argparse.Namespace) -> int:
    """Run the recorder node in the foreground until Ctrl-C."""
    params: dict[str, object] = {
        "output": args.output, "storage": args.storage, "version": args.version,
        "split_max_bytes": args.split_max_bytes,
        "split_max_duration": float(args.split_max_duration), "overwrite": args.overwrite,
    }
    if args.compression:
        params["compression"] = args.compression
    if args.regex:
        params["regex"] = args.regex
    if args.topics:
        params["topics"] = args.topics
    if args.exclude:
        params["exclude"] = args.exclude
    cmd = node_command("recorder", namespace=args.namespace, parameters=params)
    return _run(cmd, network=args.network)


def cmd_replay(args: argparse.Namespace) -> int:
    """Run the replay node in the foreground; returns when the bag is played."""
    open_bag(args.bag).close()  # a bad bag is a one-line error here, not in the child
    params: dict[str, object] = {"bag": args.bag, "rate": float(args.rate),
                                 "start_offset": float(args.start_offset), "loop": args.loop}
    if args.topics:
        params["topics"] = args.topics
    if args.remap:
        params["remap"] = args.remap
    cmd = node_command("replay", namespace=args.namespace, parameters=params)
    return _run(cmd, network=args.network)


def cmd_info(args: argparse.Namespace) -> int:
    """Print the bag summary."""
    print(bag_info(args.bag).format())
    return 0


def resolve_topic(path: str, topic: str) -> tuple[str, str]:
    """(recorded name, msgtype) of `topic`, given recorded or relative to the recording ns."""
    with open_bag(path) as bag:
        ns = bag.custom_metadata.get("seesaw/namespace", "/").rstrip("/")
        for name in (topic, f"{ns}/{topic.lstrip('/')}"):
            if name in bag.topics:
                return name, bag.topics[name].msgtype
        msg = f"{path}: no topic {topic!r} (topics: {sorted(bag.topics)})"
        raise BagError(msg)


def cmd_export(args: argparse.Namespace) -> int:
    """Export one topic; state blocks become one row per sample."""
    name, msgtype = resolve_topic(args.bag, args.topic)
    if name.rsplit("/", 1)[-1] == "state" and msgtype == "std_msgs/msg/Float64MultiArray":
        result = export_state(args.bag, name, out=args.out, fmt=args.format)
    else:
        result = export_topic(args.bag, name, out=args.out, fmt=args.format)
    print(f"{result.path}: {result.rows} rows x {len(result.columns)} columns "
          f"from {result.messages} messages of {name}")
    return 0


def cmd_recover(args: argparse.Namespace) -> int:
    """Recover a broken bag into a new one."""
    report = recover_bag(args.broken, args.out, overwrite=args.overwrite)
    print(f"{report.out_path}: recovered {report.message_count} messages "
          f"({', '.join(f'{k}: {v}' for k, v in sorted(report.counts.items()))})",
          file=sys.stdout)
    return 0
