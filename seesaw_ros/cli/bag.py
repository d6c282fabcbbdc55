"""``seesaw-rig record``, ``replay`` and ``bag info|export|recover``."""

from __future__ import annotations

import argparse
import json
import re
import shlex
import shutil
import sys
import time
from pathlib import Path
from typing import Any, NamedTuple

from seesaw_ros import __version__
from seesaw_ros.bag import bag_info, export_state, export_topic, open_bag, recover_bag
from seesaw_ros.bag.recovery import RecoveryReport
from seesaw_ros.bag.reader import recorded_json as _recorded_json
from seesaw_ros.cli.options import (
    RenamedOption,
    add_quiet_argument,
    check_bag_output,
    non_empty,
    non_negative_float,
    number,
    ros_namespace,
    timeout_seconds,
    writable_location,
)
from seesaw_ros.compare.load import recorded_setup
from seesaw_ros.errors import BagError, ExperimentError, ParameterError
from seesaw_ros.launcher import Rig, StopSignals, exit_text, supervise
from seesaw_ros.progress import Progress, Report, silent
from seesaw_ros.topics import parse_remaps, recorded_topics


class ExampleBag(NamedTuple):
    """One example bag of ``bag make-examples``: what the rig runs to record it."""

    name: str
    simulator: dict[str, Any]
    profile: dict[str, Any]


#: The example bags under ``bags/``: the named experiments' physics, recorded at 2
#: samples per tau (about 12 per cycle) to keep them a few MB in all (float64 state
#: compresses only ~2x with zstd); at that rate the analysis finds the same boundaries, to
#: 4 decimals, as at the default 8. The re-stabilization sweep uses steps of 0.5.
EXAMPLES = (
    ExampleBag("no-absorber", {"variant": "no_absorber", "real_time_factor": 0.0,
                               "sample_rate": 2.0},
               {"type": "staircase", "u_start": 0.5, "u_stop": 2.0, "step": 0.1,
                "dwell": 4000, "kick": 0.001}),
    ExampleBag("restabilization", {"preset": "paper-q1022", "real_time_factor": 0.0,
                                   "sample_rate": 2.0},
               {"type": "sweep", "u_lo": 3.0, "u_hi": 10.0, "step": 0.5, "dwell": 2000,
                "kick": 0.001}),
)
EXAMPLE_NAMESPACE = "/seesaw_example"
#: Wall seconds ``record`` and ``replay`` give their node to stop after a signal, before
#: SIGTERM and SIGKILL (a recorder finishing a large bag needs a few).
CHILD_STOP_TIMEOUT = 30.0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-commands."""
    rec = sub.add_parser("record", help="record the rig's topics to a bag (foreground)",
                         description="Record the rig's topics; the flags of ros2 bag record "
                                     "work as well (-o, -s, -e, -x, -b, -d, "
                                     "--compression-mode/--compression-format).")
    rec.add_argument("output", nargs="?", help="bag directory to create (or -o)")
    rec.add_argument("-o", "--output", dest="output_option", metavar="DIR",
                     help="bag directory to create (default: rosbag2_YYYY_MM_DD-HH_MM_SS)")
    rec.add_argument("--namespace", default="/", type=ros_namespace,
                     help="namespace of the rig to record")
    rec.add_argument("-s", "--storage", choices=("mcap", "sqlite3"), default="mcap",
                     help="storage id (default: %(default)s)")
    rec.add_argument("--bag-version", type=int, choices=(8, 9), default=9,
                     help="rosbag2 metadata version (default: %(default)s)")
    rec.add_argument("--version", action=RenamedOption, new="--bag-version", nargs="?",
                     help=argparse.SUPPRESS)
    rec.add_argument("--compression", choices=("", "zstd"), default="",
                     help="zstd: MCAP chunk compression, or per message for sqlite3")
    rec.add_argument("--compression-mode", choices=("none", "message", "file"),
                     default="none", help="as ros2 bag: message (file is not supported)")
    rec.add_argument("--compression-format", choices=("zstd",), help="as ros2 bag")
    rec.add_argument("--topics", nargs="+", help="rig topics to record (default: all)")
    rec.add_argument("-e", "--regex", default="", help="record only topics matching this regex")
    rec.add_argument("--exclude", "--exclude-topics", dest="exclude", nargs="+", default=[],
                     metavar="TOPIC", help="rig topics not to record")
    rec.add_argument("-x", "--exclude-regex", default="", metavar="REGEX",
                     help="do not record topics matching this regex")
    rec.add_argument("-b", "--max-bag-size", "--split-max-bytes", dest="split_max_bytes",
                     type=number(low=0, high=2**62, integer=True), default=0, metavar="BYTES",
                     help="split the bag into files of this size; 0: no split")
    rec.add_argument("-d", "--max-bag-duration", "--split-max-duration",
                     dest="split_max_duration", type=non_negative_float, default=0.0,
                     metavar="TAU", help="tau of sim time per file; 0: no split")
    rec.add_argument("--overwrite", action="store_true", help="replace an existing bag")
    rec.add_argument("--network", action="store_true",
                     help="allow DDS discovery beyond localhost")
    rec.set_defaults(func=cmd_record)

    rep = sub.add_parser("replay", aliases=["play"],
                         help="play a bag back onto the graph, with /clock (alias: play)")
    rep.add_argument("bag", type=non_empty)
    rep.add_argument("--namespace", default="/", type=ros_namespace,
                     help="namespace to replay into")
    rep.add_argument("-r", "--rate", type=non_negative_float, default=1.0,
                     help="speed factor; 0: as fast as possible")
    rep.add_argument("--topics", nargs="+", help="recorded topics to replay (default: all)")
    rep.add_argument("-m", "--remap", nargs="+", default=[], metavar="OLD:=NEW")
    rep.add_argument("--start-offset", type=non_negative_float, default=0.0,
                     help="tau to skip at the start")
    rep.add_argument("-l", "--loop", action="store_true")
    rep.add_argument("--progress", type=number(low=0.0, high=86400.0), default=1.0,
                     metavar="SECONDS",
                     help="print tau, %% of the bag and messages sent every SECONDS of wall "
                          "time; 0: quiet (default: %(default)s)")
    rep.add_argument("--network", action="store_true")
    rep.set_defaults(func=cmd_replay)

    bag = sub.add_parser("bag", help="inspect, export and recover bags")
    kinds = bag.add_subparsers(dest="bag_command", required=True, metavar="ACTION")
    info = kinds.add_parser("info", help="topics, counts, time range, custom metadata")
    info.add_argument("bag", type=non_empty)
    info.add_argument("-t", "--topic-name", action="store_true",
                      help="print the topic names only, one a line")
    info.add_argument("-v", "--verbose", action="store_true",
                      help="also each topic's first and last stamp and its bytes")
    info.set_defaults(func=cmd_info)
    exp = kinds.add_parser("export", help="write one topic to CSV or NPZ")
    exp.add_argument("bag", type=non_empty)
    exp.add_argument("--topic", required=True,
                     help="topic, recorded name or relative to the recording namespace")
    exp.add_argument("--format", choices=("csv", "npz"), default="csv")
    exp.add_argument("--out", required=True)
    add_quiet_argument(exp)
    exp.set_defaults(func=cmd_export)
    rcv = kinds.add_parser("recover", help="salvage a bag left by a killed recorder")
    rcv.add_argument("broken", type=non_empty)
    rcv.add_argument("out")
    rcv.add_argument("--overwrite", action="store_true")
    add_quiet_argument(rcv)
    rcv.set_defaults(func=cmd_recover)
    mk = kinds.add_parser("make-examples",
                          help="record the example bags with the live rig (MCAP + zstd)")
    mk.add_argument("--out", required=True, help="directory to hold one bag per example")
    mk.add_argument("--only", nargs="+", choices=[e.name for e in EXAMPLES],
                    help="record only these examples")
    mk.add_argument("--timeout", type=timeout_seconds, default=300.0,
                    help="wall seconds allowed per experiment (default: %(default)s)")
    add_quiet_argument(mk)
    mk.set_defaults(func=cmd_make_examples)


def _run_node(name: str, params: dict[str, object], *, namespace: str, network: bool) -> int:
    """Run one node in the foreground until it exits or a stop signal arrives.

    SIGINT, SIGTERM and SIGHUP are forwarded to the node as a clean stop (SIGINT), with
    SIGTERM and SIGKILL after :data:`CHILD_STOP_TIMEOUT`; the node runs in a session of its
    own and gets SIGTERM should this process die first. Returns the node's exit code
    (128 + the signal when it was killed).
    """
    rig = Rig(nodes=(name,), namespace=namespace, network=network, parameters={name: params})
    with StopSignals() as stop:
        try:
            rig.start()
            supervise(rig, stop)
        finally:
            codes = rig.stop(timeout=CHILD_STOP_TIMEOUT)
    code = codes[name]
    if code < 0:
        print(f"seesaw-rig: {name} {exit_text(code)}", file=sys.stderr)
        return 128 - code
    return code


def record_compression(args: argparse.Namespace) -> str:
    """The recorder's ``compression`` ('' or 'zstd') from ``--compression`` or the ros2 bag
    pair ``--compression-mode``/``--compression-format``."""
    mode, fmt = args.compression_mode, args.compression_format
    if mode == "none" and fmt:
        msg = (f"--compression-format {fmt} needs a --compression-mode; "
               "add --compression-mode message")
        raise ParameterError(msg)
    if mode == "file":
        msg = ("--compression-mode file is not supported; use --compression-mode message "
               "(zstd chunks in MCAP, per message in sqlite3)")
        raise ParameterError(msg)
    if mode == "message" and not fmt:
        msg = "--compression-mode message needs --compression-format zstd"
        raise ParameterError(msg)
    if mode == "message" and args.compression == "":
        return str(fmt)
    return str(args.compression)


def record_output(args: argparse.Namespace) -> str:
    """The bag directory: the positional, or ``-o``, or ros2 bag's default name."""
    if args.output is not None and args.output_option is not None:
        msg = (f"give the bag directory once: {args.output!r} or -o {args.output_option!r}, "
               "not both")
        raise ParameterError(msg)
    chosen = args.output if args.output is not None else args.output_option
    return chosen if chosen is not None else time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S")


def cmd_record(args: argparse.Namespace) -> int:
    """Run the recorder node in the foreground until Ctrl-C."""
    params = record_parameters(args)
    return _run_node("recorder", params, namespace=args.namespace, network=args.network)


def record_parameters(args: argparse.Namespace) -> dict[str, object]:
    """The recorder's ROS parameters for the ``record`` arguments, every one checked."""
    output = record_output(args)
    compression = record_compression(args)
    try:
        exclude = list(args.exclude) + excluded_by_regex(args.exclude_regex)
    except ParameterError as exc:
        msg = f"--exclude-regex: {exc}"
        raise ParameterError(msg) from None
    try:
        recorded_topics(args.topics, regex=args.regex, exclude=exclude)
    except ParameterError as exc:
        # Only a bad pattern is the regex's fault; "no topic left" names every selector.
        flag = "--regex" if str(exc).startswith("parameter 'regex'") else "--topics/--exclude"
        msg = f"{flag}: {exc}"
        raise ParameterError(msg) from None
    check_bag_output(output, what="output", overwrite=args.overwrite)
    params: dict[str, object] = {
        "output": output, "storage": args.storage, "version": args.bag_version,
        "split_max_bytes": args.split_max_bytes,
        "split_max_duration": float(args.split_max_duration), "overwrite": args.overwrite,
    }
    if compression:
        params["compression"] = compression
    if args.regex:
        params["regex"] = args.regex
    if args.topics:
        params["topics"] = args.topics
    if exclude:
        params["exclude"] = sorted(set(exclude))
    return params


def excluded_by_regex(regex: str) -> list[str]:
    """The rig topics (names relative to the namespace) that ``regex`` matches anywhere."""
    from seesaw_ros.topics import TOPICS

    if not regex:
        return []
    try:
        pattern = re.compile(regex)
    except re.error as exc:
        msg = f"{regex!r} is not a regular expression: {exc}"
        raise ParameterError(msg) from None
    return [t.name for t in TOPICS if pattern.search(t.name)]


def replay_parameters(bag: str, *, rate: float = 1.0, topics: list[str] | None = None,
                      remap: list[str] | None = None, start_offset: float = 0.0,
                      loop: bool = False, progress: float = 0.0) -> dict[str, object]:
    """The replay node's ROS parameters for these options.

    Strings reach the node verbatim (:func:`~seesaw_ros.launcher.node_command` quotes them).
    """
    params: dict[str, object] = {"bag": bag, "rate": float(rate),
                                 "start_offset": float(start_offset), "loop": loop,
                                 "progress": float(progress)}
    if topics:
        params["topics"] = list(topics)
    if remap:
        params["remap"] = list(remap)
    return params


def cmd_replay(args: argparse.Namespace) -> int:
    """Run the replay node in the foreground; returns when the bag is played."""
    open_bag(args.bag).close()  # a bad bag is a one-line error here, not in the child
    if args.remap:
        try:
            parse_remaps(args.remap)
        except ParameterError as exc:
            msg = f"--remap: {exc}"
            raise ParameterError(msg) from None
    params = replay_parameters(args.bag, rate=args.rate, topics=args.topics, remap=args.remap,
                               start_offset=args.start_offset, loop=args.loop,
                               progress=args.progress)
    return _run_node("replay", params, namespace=args.namespace, network=args.network)


def cmd_info(args: argparse.Namespace) -> int:
    """Print the bag summary, then the recorded experiment and analysis results
    (``-t``: the topic names only)."""
    info = bag_info(args.bag)
    if args.topic_name:
        print(info.topic_names())
        return 0
    print(info.format(verbose=args.verbose))
    print(experiment_summary(args.bag))
    return 0


def _fmt(value: object) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def experiment_summary(path: str) -> str:
    """Text: recorded parameters and variant, the wind experiment, analysis events.

    Parameters and variant come from the custom metadata (or the last recorded
    ``simulator/status``), the experiment from ``wind/schedule`` and ``wind/progress``,
    and the analysis results from ``analysis/events`` and ``analysis/plateaus``.
    """
    with open_bag(path, allow_empty=True) as bag:
        custom = bag.custom_metadata
        setup = recorded_setup(bag)
    lines = []
    params, variant = setup["params"], setup["variant"]
    lines.append(f"Model:        variant {variant or '-'}")
    if params:
        lines.append("Parameters:   " + ", ".join(f"{k}={_fmt(v)}" for k, v in params.items()))
    if "seesaw/command" in custom:
        lines.append(f"Recorded by:  {custom['seesaw/command']}")
    started = [p for p in _recorded_json(path, "wind/progress") if p.get("event") == "started"]
    for p in started:
        profile = p.get("profile")
        text = json.dumps(profile, separators=(",", ":")) if isinstance(profile, dict) else ""
        lines.append(f"Experiment:   {p.get('name') or '(unnamed)'} at tau={_fmt(p.get('t'))}"
                     f" {p.get('description') or text}".rstrip())
    schedules = _recorded_json(path, "wind/schedule")
    if schedules:
        sched = schedules[-1]
        plateaus = sched.get("plateaus", [])
        lines.append(f"Schedule:     {len(plateaus)} plateaus, tau "
                     f"{_fmt(float(sched['times'][0]))}..{_fmt(float(sched['times'][-1]))}, "
                     f"U {_fmt(min(sched['values']))}..{_fmt(max(sched['values']))}")
    events = _recorded_json(path, "analysis/events")
    plateau_reports = _recorded_json(path, "analysis/plateaus")
    if not events and not plateau_reports:
        lines.append("Analysis:     no analysis/events or analysis/plateaus recorded")
        return "\n".join(lines)
    kinds: dict[str, int] = {}
    for e in events:
        kinds[e.get("type", "?")] = kinds.get(e.get("type", "?"), 0) + 1
    lines.append(f"Analysis:     {len(events)} events ("
                 + ", ".join(f"{k}: {n}" for k, n in sorted(kinds.items()))
                 + f"), {len(plateau_reports)} plateau reports")
    for e in events:
        if e.get("type") == "transition":
            lines.append(f"  transition {e.get('previous')} -> {e.get('kind')} at "
                         f"U={_fmt(e.get('u'))}, tau={_fmt(e.get('t'))}")
        elif e.get("type") == "boundary":
            lines.append(f"  boundary {e.get('kind')} U={_fmt(e.get('u'))} "
                         f"({e.get('method')}, {e.get('direction')} leg)")
    return "\n".join(lines)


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
    if Path(args.out).is_dir():
        msg = f"--out {args.out!r} is a directory; give a file name"
        raise BagError(msg)
    writable_location(args.out, what="--out", probe=True)
    name, msgtype = resolve_topic(args.bag, args.topic)
    export = (export_state if name.rsplit("/", 1)[-1] == "state"
              and msgtype == "std_msgs/msg/Float64MultiArray" else export_topic)
    with Progress(f"bag export {name}", quiet=args.quiet) as progress:
        result = export(args.bag, name, out=args.out, fmt=args.format, progress=progress)
    print(f"{result.path}: {result.rows} rows x {len(result.columns)} columns "
          f"from {result.messages} messages of {name}")
    return 0


def cmd_recover(args: argparse.Namespace) -> int:
    """Recover a broken bag into a new one."""
    check_bag_output(args.out, what="out", overwrite=args.overwrite)
    with Progress("bag recover", quiet=args.quiet) as progress:
        progress(f"scanning {args.broken}")
        report = recover_bag(args.broken, args.out, overwrite=args.overwrite)
    print(f"{report.out_path}: recovered {report.message_count} messages "
          f"({', '.join(f'{k}: {v}' for k, v in sorted(report.counts.items()))})",
          file=sys.stdout)
    for line in recovery_notes(report):
        print(line, file=sys.stderr)
    return 0


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def recovery_notes(report: RecoveryReport) -> list[str]:
    """One line per storage file that lost anything: each skipped byte range, or the cause."""
    lines = []
    for f in report.files:
        for skip in f.skipped:
            lines.append(f"recover: {f.name}: skipped {skip.describe()}")
        if not f.skipped and f.problem:
            lines.append(f"recover: {f.name}: {f.problem}")
    skips = [s for f in report.files for s in f.skipped]
    if skips:
        known = sum(s.messages for s in skips if s.messages is not None)
        unknown = sum(s.messages is None for s in skips)
        extra = f" and {_count(unknown, 'range')} of unknown content" if unknown else ""
        # sqlite3 skips whole rows (exact counts); MCAP skips bytes, counted by chunk indexes.
        rows = all(s.unit == "rows" for s in skips)
        what, source = ("row", "") if rows else ("byte", " per their indexes")
        lines.append(f"recover: skipped {_count(len(skips), f'damaged {what} range')} "
                     f"({known} messages lost{source}{extra}); all else was kept")
    return lines


def record_example(example: ExampleBag, out: Path, *, command: str, timeout: float,
                   progress: Report = silent) -> Path:
    """Run recorder, simulator, wind and analysis; record `example` into ``out/<name>``.

    Raises:
        BagError: The bag exists already.
        ExperimentError: The experiment was refused or did not finish in `timeout`.

    """
    from seesaw_ros.nodes.client import RigClient, RigClientError

    bag = out / example.name
    if bag.exists():
        msg = f"{bag}: exists; remove it first (example bags are never overwritten)"
        raise BagError(msg)
    log_dir = out / f".{example.name}.logs"
    rig = Rig(nodes=("recorder", "simulator", "wind", "analysis"), namespace=EXAMPLE_NAMESPACE,
              parameters={"recorder": {"output": str(bag), "compression": "zstd",
                                       "command_line": command},
                          "simulator": example.simulator},
              log_dir=log_dir)
    progress(f"{example.name}: starting the rig")
    rig.start()
    try:
        with RigClient(EXAMPLE_NAMESPACE) as c:
            if not c.spin_until(lambda: c.node.count_subscribers("state") >= 2, 30.0):
                msg = f"{example.name}: recorder and analysis did not subscribe to state"
                raise ExperimentError(msg)
            answer = c.send({"action": "start", "name": example.name,
                             "profile": example.profile}, timeout=30)
            if not answer.get("accepted"):
                msg = f"{example.name}: the wind node refused the experiment: {answer}"
                raise ExperimentError(msg)
            def level(ev: dict) -> None:
                if ev.get("event") == "level":
                    progress(f"{example.name}: level {ev['index'] + 1}/{ev['levels']}, "
                             f"U = {ev['u']:g}")

            try:
                c.wait_finished(timeout=timeout, command_id=answer["id"], on_progress=level)
            except RigClientError as exc:
                msg = f"{example.name}: {exc}"
                raise ExperimentError(msg) from None
            c.spin_until(lambda: len(c.plateaus) >= answer["levels"], 30.0)
            # The end-of-schedule marker reaches the recorder; one more status after it.
            c.spin_until(lambda: False, 2.0)
    finally:
        codes = rig.stop()
    if any(code != 0 for code in codes.values()):
        exits = rig.describe_exits(codes, sep="; ")
        msg = f"{example.name}: {exits}"
        raise ExperimentError(msg)
    shutil.rmtree(log_dir, ignore_errors=True)
    return bag


def cmd_make_examples(args: argparse.Namespace) -> int:
    """Record the example bags with the live rig, then print their size and counts."""
    out = writable_location(args.out, what="--out", create=True, directory=True)
    command = shlex.join(["seesaw-rig", *sys.argv[1:]]) if sys.argv[1:] else (
        f"seesaw-rig bag make-examples --out {shlex.quote(args.out)}")
    for example in EXAMPLES:
        if args.only and example.name not in args.only:
            continue
        t0 = time.monotonic()
        with Progress("bag make-examples", quiet=args.quiet) as progress:
            bag = record_example(example, out, command=f"{command} (seesaw_ros {__version__})",
                                 timeout=args.timeout, progress=progress)
        info = bag_info(bag)
        print(f"{bag}: {info.size_bytes / 1e6:.2f} MB, {info.message_count} messages, "
              f"{info.duration_ns / 1e9:g} tau, recorded in {time.monotonic() - t0:.1f} s")
    return 0
