"""The rig's topic and service contract: names, types, QoS. Pure data, no rclpy.

Names are relative to the rig's namespace, except ``/clock`` and ``/diagnostics`` which
follow the ROS conventions (a namespaced rig remaps ``/clock`` to ``<ns>/clock``; see the
launcher). ``msgs_docs/`` documents each entry, and a test checks both against the live
graph.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from typing import NamedTuple


class QosSpec(NamedTuple):
    """A QoS profile in words: reliability, durability, history depth (0: keep all)."""

    reliable: bool = True
    transient_local: bool = False
    depth: int = 10


class TopicSpec(NamedTuple):
    """One topic: relative name, ROS type, QoS and the node that publishes it."""

    name: str
    msgtype: str
    qos: QosSpec
    publisher: str


class ServiceSpec(NamedTuple):
    """One service: relative name, ROS type and the node that serves it."""

    name: str
    srvtype: str
    server: str


STATE_QOS = QosSpec(reliable=True, depth=1000)
LATCHED = QosSpec(reliable=True, transient_local=True, depth=1)
EVENTS = QosSpec(reliable=True, transient_local=True, depth=1000)
CLOCK_QOS = QosSpec(reliable=False, depth=10)

#: Column order of a state block (std_msgs/Float64MultiArray, rows of samples).
STATE_COLUMNS = ("t", "psi", "dpsi", "w", "dw", "u")
STATE_LABELS = ("samples", ",".join(STATE_COLUMNS))
#: Column order of a ``simulator/wind`` block: the wind applied at each state sample.
WIND_COLUMNS = ("t", "u")
WIND_LABELS = ("samples", ",".join(WIND_COLUMNS))
#: Column order of an analysis estimate (std_msgs/Float64MultiArray, one row).
ESTIMATE_COLUMNS = ("t", "u", "amplitude", "frequency", "growth_rate", "state")
#: ``layout.dim[0].label`` of an estimate (bags before it have an empty layout).
ESTIMATE_LABEL = ",".join(ESTIMATE_COLUMNS)

SIMULATOR, WIND, ANALYSIS = "seesaw_simulator", "seesaw_wind", "seesaw_analysis"
RECORDER = "seesaw_recorder"
REPLAY = "seesaw_replay"

TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec("/clock", "rosgraph_msgs/msg/Clock", CLOCK_QOS, SIMULATOR),
    TopicSpec("state", "std_msgs/msg/Float64MultiArray", STATE_QOS, SIMULATOR),
    # With every state block: the wind applied at its samples (the gust included).
    TopicSpec("simulator/wind", "std_msgs/msg/Float64MultiArray", STATE_QOS, SIMULATOR),
    TopicSpec("joint_states", "sensor_msgs/msg/JointState", QosSpec(reliable=False), SIMULATOR),
    TopicSpec("wind/applied", "std_msgs/msg/Float64", QosSpec(reliable=True, depth=10000),
              SIMULATOR),
    TopicSpec("simulator/status", "std_msgs/msg/String", LATCHED, SIMULATOR),
    # Keep 100: the rolling horizon republishes it, and a recorder must see every one.
    TopicSpec("wind/schedule", "std_msgs/msg/String",
              QosSpec(reliable=True, transient_local=True, depth=100), WIND),
    TopicSpec("wind/status", "std_msgs/msg/String", EVENTS, WIND),
    TopicSpec("wind/progress", "std_msgs/msg/String", EVENTS, WIND),
    TopicSpec("analysis/estimate", "std_msgs/msg/Float64MultiArray",
              QosSpec(reliable=True, depth=1000), ANALYSIS),
    TopicSpec("analysis/plateaus", "std_msgs/msg/String", EVENTS, ANALYSIS),
    TopicSpec("analysis/events", "std_msgs/msg/String", EVENTS, ANALYSIS),
    TopicSpec("analysis/prediction", "std_msgs/msg/String", EVENTS, ANALYSIS),
    TopicSpec("recorder/status", "std_msgs/msg/String", LATCHED, RECORDER),
    TopicSpec("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
              QosSpec(reliable=True, depth=1000), "*"),
)

#: Topics the rig subscribes to (commands), with the node that listens.
INPUTS: tuple[TopicSpec, ...] = (
    # Keep all: a burst of commands is queued, never overwritten (keep-last 100 answered
    # only ~130 of 500 commands sent back to back).
    TopicSpec("wind/command", "std_msgs/msg/String", QosSpec(reliable=True, depth=0), WIND),
)

SERVICES: tuple[ServiceSpec, ...] = (
    ServiceSpec("simulator/reset", "std_srvs/srv/Trigger", SIMULATOR),
    ServiceSpec("simulator/pause", "std_srvs/srv/SetBool", SIMULATOR),
    ServiceSpec("simulator/kick", "std_srvs/srv/Trigger", SIMULATOR),
    ServiceSpec("replay/pause", "std_srvs/srv/SetBool", REPLAY),
)


def topic(name: str) -> TopicSpec:
    """The spec of a published topic by relative name."""
    for spec in (*TOPICS, *INPUTS):
        if spec.name == name:
            return spec
    msg = f"unknown rig topic {name!r}"
    raise KeyError(msg)


def recorded_topics(names: Sequence[str] | None = None, *, regex: str = "",
                    exclude: Iterable[str] = ()) -> list[TopicSpec]:
    """The rig topics a recorder with these selections records (default: all of them).

    Raises:
        ParameterError: an unknown topic name, a bad regex, or nothing left to record.
    """
    from seesaw_ros.errors import ParameterError

    known = {t.name: t for t in TOPICS}
    names = list(names) if names else list(known)
    try:
        pattern = re.compile(regex) if regex else None
    except re.error as exc:
        msg = f"parameter 'regex' {regex!r} is not a regular expression: {exc}"
        raise ParameterError(msg) from None
    excluded = set(exclude)
    specs = []
    for name in [*names, *sorted(excluded)]:  # an unknown excluded name is no silent no-op
        if name not in known:
            msg = f"topic {name!r} is not a rig topic (known: {', '.join(sorted(known))})"
            raise ParameterError(msg)
    for name in names:
        if name in excluded or (pattern is not None and not pattern.search(name)):
            continue
        specs.append(known[name])
    if not specs:
        msg = f"no topic left to record (topics={names}, regex, exclude={sorted(excluded)})"
        raise ParameterError(msg)
    return specs


def parse_remaps(remaps: list[str]) -> dict[str, str]:
    """``['old:=new', ...]`` -> ``{'old': 'new'}``.

    Raises:
        ParameterError: an item not of the form ``old:=new``.
    """
    from seesaw_ros.errors import ParameterError

    out = {}
    for item in remaps:
        old, sep, new = item.partition(":=")
        if not sep or not old or not new:
            msg = f"remap {item!r} is not of the form 'old:=new'"
            raise ParameterError(msg)
        out[old] = new
    return out
