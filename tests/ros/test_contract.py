"""The topic and service contract: msgs_docs/, seesaw_ros.topics and the live graph agree.

The pure tests compare the machine-readable header of every page in ``msgs_docs`` with
``TOPICS``, ``INPUTS`` and ``SERVICES``. The live tests start the simulator, wind,
analysis and recorder nodes as real processes (localhost-only DDS, this run's own domain id), run a
short experiment through ``wind/command`` and compare what the graph shows with the pages:
who publishes, subscribes and serves what, with which type and offered QoS, and which
JSON keys the messages carry.

History depth is not part of DDS discovery (a remote endpoint's depth reads as 0), so
depth is checked by behaviour on the transient-local topics: a late subscriber must get
exactly the history the documented depth keeps.
"""

from __future__ import annotations

import importlib
import json
import math
import re
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, NamedTuple

import pytest

from seesaw_ros import topics
from seesaw_ros.launcher import DEFAULT_NODES, Rig
from seesaw_ros.wind.commands import parse_command
from seesaw_ros.wind.schedule import WindSchedule

pytestmark = pytest.mark.ros

DOCS = Path(__file__).resolve().parents[2] / "msgs_docs"
HEADER = re.compile(r"<!-- contract: (?P<body>[^>]*?) -->")
#: The nodes the live test starts (launcher short names) and their ROS node names.
LIVE_NODES = (*DEFAULT_NODES, "recorder")
RIG_NODES = (topics.SIMULATOR, topics.WIND, topics.ANALYSIS, topics.RECORDER)
INTERNAL_TOPICS = {"/rosout", "/parameter_events"}
INTERNAL_SERVICES = {"describe_parameters", "get_parameter_types", "get_parameters",
                     "get_type_description", "list_parameters", "set_parameters",
                     "set_parameters_atomically"}
JSON_TOPICS = ("simulator/status", "wind/schedule", "wind/status", "wind/progress",
               "analysis/plateaus", "analysis/events", "analysis/prediction",
               "recorder/status")
#: Seconds to wait for the rig before failing: a guard against a hung rig, not a measurement.
PATIENCE = 60.0


class Entry(NamedTuple):
    """One contract entry in the words of the page headers."""

    kind: str  # 'topic' (published), 'input' (subscribed) or 'service'
    name: str
    type: str
    node: str
    reliability: str = ""
    durability: str = ""
    depth: int = 0


# --- the contract on paper ------------------------------------------------------------
def page_path(kind: str, name: str) -> Path:
    """Where the page of a topic or service lives."""
    folder = "services" if kind == "service" else "topics"
    return DOCS / folder / (name.replace("/", "__") + ".md")


def contract_entries() -> set[Entry]:
    """The contract as ``seesaw_ros.topics`` states it."""
    def qos(spec: topics.QosSpec) -> tuple[str, str, int]:
        return ("reliable" if spec.reliable else "best_effort",
                "transient_local" if spec.transient_local else "volatile", spec.depth)

    out = {Entry("topic", t.name, t.msgtype, t.publisher, *qos(t.qos)) for t in topics.TOPICS}
    out |= {Entry("input", t.name, t.msgtype, t.publisher, *qos(t.qos)) for t in topics.INPUTS}
    out |= {Entry("service", s.name, s.srvtype, s.server) for s in topics.SERVICES}
    return out


def parse_header(path: Path) -> Entry:
    """The entry a page's first line declares."""
    first = path.read_text(encoding="utf-8").splitlines()[0]
    m = HEADER.fullmatch(first.strip())
    assert m, f"{path.relative_to(DOCS)}: first line is not a contract header: {first!r}"
    fields = dict(item.split("=", 1) for item in m["body"].split())
    if "service" in fields:
        assert set(fields) == {"service", "type", "server"}, f"{path.name}: {sorted(fields)}"
        return Entry("service", fields["service"], fields["type"], fields["server"])
    kind, node_key = ("input", "subscriber") if "subscriber" in fields else ("topic", "publisher")
    expected = {"topic", "type", node_key, "reliability", "durability", "depth"}
    assert set(fields) == expected, f"{path.name}: keys {sorted(fields)}, want {sorted(expected)}"
    return Entry(kind, fields["topic"], fields["type"], fields[node_key], fields["reliability"],
                 fields["durability"], int(fields["depth"]))


def documented_entries() -> dict[Path, Entry]:
    """Every page under topics/ and services/ with the entry its header declares."""
    pages = sorted([*DOCS.glob("topics/*.md"), *DOCS.glob("services/*.md")])
    return {p: parse_header(p) for p in pages}


def section_keys(path: Path, heading: str) -> set[str]:
    """First-column backticked names of the tables under headings that contain ``heading``."""
    keys: set[str] = set()
    inside = False
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("#"):
            inside = heading in line
        elif inside and line.startswith("| `"):
            keys.add(line.split("`")[1])
    return keys


def json_examples(path: Path) -> list[Any]:
    """The parsed ```json blocks of a page (strict: no NaN or Infinity)."""
    def no_constants(token: str) -> None:
        msg = f"{path.name}: JSON example holds {token}"
        raise ValueError(msg)

    blocks = re.findall(r"```json\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)
    return [json.loads(b, parse_constant=no_constants) for b in blocks]


# --- pure tests -------------------------------------------------------------------------
def test_page_headers_equal_the_contract() -> None:
    """The headers of msgs_docs/topics and msgs_docs/services are exactly topics.py."""
    documented = set(documented_entries().values())
    contract = contract_entries()
    assert documented == contract, (f"only on the pages: {sorted(documented - contract)}; "
                                    f"only in topics.py: {sorted(contract - documented)}")


def test_pages_are_named_after_their_entries() -> None:
    """Each page's file name is its entry's name with '/' replaced by '__'."""
    for path, entry in documented_entries().items():
        assert path == page_path(entry.kind, entry.name), f"{path.name} declares {entry.name!r}"


def test_readme_indexes_every_entry() -> None:
    """README.md has a table row per entry with its name, type, node and page link."""
    rows = [r for r in (DOCS / "README.md").read_text(encoding="utf-8").splitlines()
            if r.startswith("| `")]
    for e in contract_entries():
        link = str(page_path(e.kind, e.name).relative_to(DOCS))
        row = [r for r in rows if r.startswith(f"| `{e.name}` |")]
        assert len(row) == 1, f"README index: {len(row)} rows for {e.name!r}"
        for part in (f"`{e.type}`", f"`{e.node}`", f"]({link})"):
            assert part in row[0], f"README index row of {e.name!r} lacks {part!r}: {row[0]}"
        assert (DOCS / link).is_file()
    assert (DOCS / "wind_command_schema.md").is_file()


def test_json_examples_are_valid_and_documented() -> None:
    """JSON examples parse strictly and use only the keys their page documents."""
    for name in JSON_TOPICS:
        path = page_path("topic", name)
        examples = json_examples(path)
        assert examples, f"{path.name} has no JSON example"
        documented = section_keys(path, "JSON keys")
        for ex in examples:
            assert set(ex) <= documented, f"{path.name}: undocumented {set(ex) - documented}"
    for ex in json_examples(page_path("topic", "wind/schedule")):
        assert WindSchedule.from_dict(ex).to_dict() == ex
    for ex in json_examples(page_path("input", "wind/command")):
        parse_command(json.dumps(ex))


# --- the live graph ---------------------------------------------------------------------
def fqn(name: str, ns: str) -> str:
    """The resolved name of a contract name in rig namespace ``ns``."""
    if name == "/clock":
        return "/clock" if ns == "/" else f"{ns}/clock"
    if name.startswith("/"):
        return name
    return f"{ns.rstrip('/')}/{name}"


def interface(typename: str) -> type:
    """The Python class of a ROS interface name such as ``std_srvs/srv/Trigger``."""
    package, kind, name = typename.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def _publishes(entry: topics.TopicSpec, node: str) -> bool:
    return entry.publisher in (node, "*")


class LiveRig(NamedTuple):
    """What the live run saw."""

    ns: str
    publishers: dict[str, dict[str, list[str]]]
    subscriptions: dict[str, dict[str, list[str]]]
    services: dict[str, dict[str, list[str]]]
    offered: dict[str, list[tuple[str, str, str, str]]]  # topic -> (node ns, node, rel, dur)
    requested: dict[str, list[tuple[str, str, str, str]]]
    received: dict[str, list[Any]]
    late: dict[str, list[Any]]
    status_seen_before_late: int
    responses: dict[str, list[tuple[bool, str]]]
    exit_codes: dict[str, int]


class Probe:
    """A plain rclpy node in a context of its own, subscribed to every rig topic."""

    def __init__(self, ns: str) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        self.ns = ns
        self.context = rclpy.Context()
        rclpy.init(context=self.context, args=[])
        self.node = Node("contract_probe", context=self.context, start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.received: dict[str, list[Any]] = {t.name: [] for t in topics.TOPICS}
        self.subscriptions: dict[str, Any] = {}

    def subscribe(self, name: str, sink: list[Any], *, depth: int | None = None) -> None:
        from seesaw_ros.nodes.common import qos

        spec = topics.topic(name)
        q = spec.qos if depth is None else spec.qos._replace(depth=depth)
        if name in JSON_TOPICS:
            def keep(m: Any) -> None:
                sink.append(json.loads(m.data))
        else:
            keep = sink.append
        self.subscriptions[name] = self.node.create_subscription(
            interface(spec.msgtype), fqn(name, self.ns), keep, qos(q))

    def spin_until(self, done: Callable[[], bool], what: str) -> None:
        deadline = time.monotonic() + PATIENCE
        while not done():
            assert time.monotonic() < deadline, f"gave up waiting for {what}"
            self.executor.spin_once(timeout_sec=0.05)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)

    def call(self, name: str, srvtype: str, **request: Any) -> tuple[bool, str]:
        cls = interface(srvtype)
        client = self.node.create_client(cls, fqn(name, self.ns))
        self.spin_until(client.service_is_ready, f"service {name}")
        future = client.call_async(cls.Request(**request))
        self.spin_until(future.done, f"the answer of {name}")
        res = future.result()
        return bool(res.success), str(res.message)

    def graph(self, query: str, node: str) -> dict[str, list[str]]:
        return dict(getattr(self.node, query)(node, self.ns))

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def _expected_publishers(node: str, ns: str) -> dict[str, list[str]]:
    return {fqn(t.name, ns): [t.msgtype] for t in topics.TOPICS if _publishes(t, node)}


def _expected_services(node: str, ns: str) -> dict[str, list[str]]:
    return {fqn(s.name, ns): [s.srvtype] for s in topics.SERVICES if s.server == node}


def _rig_endpoints(probe: Probe, node: str) -> tuple[dict, dict, dict]:
    own = f"{probe.ns.rstrip('/')}/{node}/"
    pubs = {k: v for k, v in probe.graph("get_publisher_names_and_types_by_node", node).items()
            if k not in INTERNAL_TOPICS}
    subs = {k: v for k, v in probe.graph("get_subscriber_names_and_types_by_node", node).items()
            if k not in INTERNAL_TOPICS}
    srvs = {k: v for k, v in probe.graph("get_service_names_and_types_by_node", node).items()
            if not (k.startswith(own) and k[len(own):] in INTERNAL_SERVICES)}
    return pubs, subs, srvs


def _snapshot(probe: Probe) -> tuple | None:
    """The rig nodes' endpoints, or None while one of the nodes is not in the graph."""
    present = {(ns, n) for n, ns in probe.node.get_node_names_and_namespaces()}
    if not all((probe.ns, n) in present for n in RIG_NODES):
        return None
    try:
        return tuple(repr(_rig_endpoints(probe, n)) for n in RIG_NODES)
    except Exception:  # noqa: BLE001 - a node left the graph between the two queries
        return None


def _settled(probe: Probe) -> Callable[[], bool]:
    """True once every rig node is in the graph and its endpoints held still for 1 s."""
    last: list[Any] = [None, 0.0]

    def done() -> bool:
        snap = _snapshot(probe)
        if snap is None or snap != last[0]:
            last[:] = [snap, time.monotonic()]
            return False
        return time.monotonic() - last[1] >= 1.0

    return done


def _qos_words(info: Any) -> tuple[str, str, str, str]:
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    q = info.qos_profile
    rel = {ReliabilityPolicy.RELIABLE: "reliable",
           ReliabilityPolicy.BEST_EFFORT: "best_effort"}.get(q.reliability, str(q.reliability))
    dur = {DurabilityPolicy.VOLATILE: "volatile",
           DurabilityPolicy.TRANSIENT_LOCAL: "transient_local"}.get(q.durability,
                                                                     str(q.durability))
    return info.node_namespace, info.node_name, rel, dur


STAIRCASE = {"action": "start", "name": "contract-2", "profile": {
    "type": "staircase", "levels": [5.0, 5.8], "dwell": 1500, "kick": 0.01}}
SHORT = {"action": "start", "name": "contract-1", "profile": {
    "type": "staircase", "levels": [4.0], "dwell": 200, "kick": 0.01}}
REJECTED = {"action": "start", "name": "too-windy", "profile": {"type": "constant", "u": 80}}


def _run_live(ns: str, log_dir: Path) -> LiveRig:
    from std_msgs.msg import String

    from seesaw_ros.nodes.common import topic_qos

    rig = Rig(nodes=LIVE_NODES, namespace=ns, log_dir=log_dir,
              parameters={"recorder": {"output": str(log_dir / "bag")}})
    probe: Probe | None = None
    exit_codes: dict[str, int] = {}
    try:
        rig.start()
        probe = Probe(ns)
        for t in topics.TOPICS:
            probe.subscribe(t.name, probe.received[t.name])
        command = probe.node.create_publisher(String, fqn("wind/command", ns),
                                              topic_qos("wind/command"))

        def alive() -> bool:
            assert not rig.failed(), f"rig node(s) exited: {rig.failed()}; logs in {log_dir}"
            return True

        settled = _settled(probe)
        probe.spin_until(lambda: alive() and settled(), "the rig's endpoints to settle")
        probe.spin_until(lambda: alive() and command.get_subscription_count() > 0,
                         "the wind node to match wind/command")
        # The graph lists a publisher before DDS has matched it with the probe's
        # subscription; the simulator does not wait for the probe, so without this the
        # probe could miss the first experiment's blocks (seen on a loaded machine).
        probe.spin_until(lambda: alive() and all(
            probe.subscriptions[t.name].get_publisher_count() > 0 for t in topics.TOPICS),
            "DDS to match the probe's subscriptions")
        got = probe.received
        progress = got["wind/progress"]

        def finished(name: str) -> Callable[[], bool]:
            return lambda: alive() and any(
                e["event"] == "finished" and e["name"] == name for e in progress)

        for cmd in (SHORT, REJECTED, STAIRCASE):
            answers = len(got["wind/status"])
            command.publish(String(data=json.dumps(cmd)))
            probe.spin_until(lambda a=answers: len(got["wind/status"]) > a,
                             f"the answer to {cmd['name']}")
            if cmd is not REJECTED:
                probe.spin_until(finished(cmd["name"]), f"experiment {cmd['name']} to finish")
        end = next(e["t"] for e in progress if e["event"] == "finished"
                   and e["name"] == STAIRCASE["name"])
        probe.spin_until(lambda: alive() and any(
            m.data[0] >= end for m in got["analysis/estimate"]), "the analysis to catch up")
        probe.spin_for(1.0)  # let the last events and a heartbeat arrive

        seen_before_late = max(_sequence(m) for m in got["simulator/status"])
        late: dict[str, list[Any]] = {}
        for name in JSON_TOPICS:
            late[name] = []
            probe.subscribe(name, late[name], depth=10_000)
        probe.spin_until(lambda: all(late[n] for n in late), "late-joiner history")
        probe.spin_for(1.0)

        srv = {s.name: s.srvtype for s in topics.SERVICES}
        responses = {
            "simulator/pause": [probe.call("simulator/pause", srv["simulator/pause"], data=True),
                                probe.call("simulator/pause", srv["simulator/pause"], data=False)],
            "simulator/kick": [probe.call("simulator/kick", srv["simulator/kick"])],
            "simulator/reset": [probe.call("simulator/reset", srv["simulator/reset"])],
        }
        publishers, subscriptions, services = {}, {}, {}
        for node in RIG_NODES:
            publishers[node], subscriptions[node], services[node] = _rig_endpoints(probe, node)
        offered = {t.name: [_qos_words(i) for i in
                            probe.node.get_publishers_info_by_topic(fqn(t.name, ns))]
                   for t in (*topics.TOPICS, *topics.INPUTS)}
        requested = {t.name: [_qos_words(i) for i in
                              probe.node.get_subscriptions_info_by_topic(fqn(t.name, ns))]
                     for t in (*topics.TOPICS, *topics.INPUTS)}
        return LiveRig(ns, publishers, subscriptions, services, offered, requested,
                       {k: list(v) for k, v in got.items()}, late, seen_before_late,
                       responses, exit_codes)
    finally:
        if probe is not None:
            probe.close()
        exit_codes.update(rig.stop())


@pytest.fixture(scope="module", params=["/", "/contract_rig"], ids=["root", "namespaced"])
def live(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
         ) -> Iterator[LiveRig]:
    """A rig run in the root namespace and in a namespace of its own."""
    pytest.importorskip("rclpy")
    log_dir = tmp_path_factory.mktemp("rig_logs")
    yield _run_live(request.param, log_dir)


@pytest.mark.parametrize("node", RIG_NODES)
def test_node_publishes_exactly_its_documented_topics(live: LiveRig, node: str) -> None:
    """Each node advertises its documented topics, with their types, and no others."""
    want = _expected_publishers(node, live.ns)
    have = live.publishers[node]
    wrong = {k: (have[k], want[k]) for k in set(have) & set(want) if have[k] != want[k]}
    assert have == want, (f"{node}: undocumented {sorted(set(have) - set(want))}, "
                          f"missing {sorted(set(want) - set(have))}, wrong types {wrong}")


@pytest.mark.parametrize("node", RIG_NODES)
def test_node_serves_exactly_its_documented_services(live: LiveRig, node: str) -> None:
    """Each node offers its documented services (besides the parameter ones) and no others."""
    assert live.services[node] == _expected_services(node, live.ns)


@pytest.mark.parametrize("node", RIG_NODES)
def test_node_subscribes_only_to_documented_topics(live: LiveRig, node: str) -> None:
    """Every subscription of a rig node is a documented topic, with the documented type."""
    documented = {fqn(t.name, live.ns): [t.msgtype] for t in (*topics.TOPICS, *topics.INPUTS)}
    for name, types in live.subscriptions[node].items():
        assert documented.get(name) == types, f"{node} subscribes to {name} {types}"
    for t in topics.INPUTS:
        if t.publisher == node:
            assert live.subscriptions[node].get(fqn(t.name, live.ns)) == [t.msgtype]


def test_offered_qos_is_documented(live: LiveRig) -> None:
    """Rig publishers offer, and the input's listener requests, the documented QoS.

    Who publishes is the business of the publisher test; here every rig endpoint found
    must have the documented reliability and durability.
    """
    problems = []
    for e in sorted(contract_entries()):
        if e.kind == "service":
            continue
        seen = live.requested[e.name] if e.kind == "input" else live.offered[e.name]
        nodes = set(RIG_NODES) if e.node == "*" else {e.node}
        ours = [s for s in seen if s[0] == live.ns and s[1] in nodes]
        if not ours:
            problems.append(f"{e.name}: no endpoint of {e.node}")
        problems += [f"{e.name} by {node}: {rel}, {dur}" for _, node, rel, dur in ours
                     if (rel, dur) != (e.reliability, e.durability)]
    assert not problems


def _sequence(status: dict) -> int:
    """A simulator status's own number: it counts itself in ``sent``."""
    return int(status["sent"]["simulator/status"])


def test_latched_topics_keep_their_documented_depth(live: LiveRig) -> None:
    """A late subscriber gets every schedule so far (depth 100) but only the current status
    (depth 1)."""
    schedules = live.received["wind/schedule"]
    assert 2 <= len(schedules) < topics.topic("wind/schedule").qos.depth
    assert live.late["wind/schedule"] == schedules
    # Heartbeats keep coming, so the late subscriber may also get newer statuses; with a
    # depth above 1 its first one would be older than the newest the early one had seen.
    first = _sequence(live.late["simulator/status"][0])
    assert first >= live.status_seen_before_late > 1


def test_event_topics_keep_their_history(live: LiveRig) -> None:
    """Depth 1000: a late subscriber gets every event so far (fewer than 1000 here)."""
    for name in ("wind/status", "wind/progress", "analysis/plateaus", "analysis/events"):
        early = live.received[name]
        assert 0 < len(early) < topics.topic(name).qos.depth, f"{len(early)} on {name}"
        assert live.late[name] == early, name


def test_json_payloads_use_documented_keys(live: LiveRig) -> None:
    """Every key of every JSON message seen is documented on its topic's page."""
    for name in JSON_TOPICS:
        documented = section_keys(page_path("topic", name), "JSON keys")
        for msg in live.received[name]:
            assert set(msg) <= documented, f"{name}: undocumented {set(msg) - documented}"
    status = live.received["simulator/status"][-1]
    assert set(status["sent"]) <= {t.name for t in topics.TOPICS}
    answers = live.received["wind/status"]
    assert [a["accepted"] for a in answers] == [True, False, True]
    for sched in live.received["wind/schedule"]:
        WindSchedule.from_dict(sched)


def test_numeric_payloads_have_the_documented_layout(live: LiveRig) -> None:
    """State blocks: labelled (samples, 6) layout, contiguous, an empty end marker; estimates
    are 6-value rows with their columns named; joint states name psi and w."""
    period = 1.0 / live.received["simulator/status"][-1]["sample_rate"]
    blocks = [m for m in live.received["state"] if m.layout.dim[0].size]
    assert len(blocks) > 1
    t_prev = math.nan
    for m in live.received["state"]:
        d0, d1 = m.layout.dim
        assert (d0.label, d1.label) == topics.STATE_LABELS
        assert d1.size == len(topics.STATE_COLUMNS) and len(m.data) == d0.size * d1.size
        if d0.size:
            # Reliable delivery once matched: each block starts one sample after the last.
            assert math.isnan(t_prev) or math.isclose(m.data[0], t_prev + period,
                                                      rel_tol=1e-12), (m.data[0], t_prev)
            t_prev = m.data[-6]
    # One end-of-schedule marker per experiment that reached its end (both did).
    assert sum(m.layout.dim[0].size == 0 for m in live.received["state"]) == 2
    for m in live.received["analysis/estimate"]:
        assert [(d.label, d.size, d.stride) for d in m.layout.dim] == [
            (topics.ESTIMATE_LABEL, 6, 6)]
        assert len(m.data) == len(topics.ESTIMATE_COLUMNS)
        assert m.data[5] in range(6)
    for m in live.received["joint_states"]:
        assert list(m.name) == ["psi", "w"]
    assert live.received["/clock"] and live.received["wind/applied"]


def test_diagnostics_key_values_are_documented(live: LiveRig) -> None:
    """Each rig node's diagnostic key-values are in its table of the /diagnostics page."""
    page = page_path("topic", "/diagnostics")
    tables = {topics.SIMULATOR: section_keys(page, "Simulator key-values"),
              topics.ANALYSIS: section_keys(page, "Analysis key-values"),
              topics.WIND: section_keys(page, "Wind key-values"),
              topics.RECORDER: section_keys(page, "Recorder key-values")}
    seen: dict[str, set[str]] = {}
    for arr in live.received["/diagnostics"]:
        for status in arr.status:
            ns, _, node = status.name.rpartition("/")
            if (ns or "/") != live.ns or node not in tables:
                continue  # another rig's, on the shared absolute topic
            keys = seen.setdefault(node, set())
            sent = {f"sent/{t.name}" for t in topics.TOPICS if _publishes(t, node)}
            for kv in status.values:
                assert kv.key in tables[node] or kv.key in sent, f"{node}: {kv.key!r}"
                keys.add(kv.key)
            # One clock for every node: the system clock, not sim time (a few thousand tau).
            assert abs(arr.header.stamp.sec - time.time()) < 3600, (node, arr.header.stamp)
    assert set(seen) >= {topics.SIMULATOR, topics.ANALYSIS}
    for node, keys in seen.items():  # and no documented row is stale (but 'sent/<topic>')
        documented = {k for k in tables[node] if "<" not in k}
        assert documented <= keys, (node, documented - keys)


def test_services_answer_as_documented(live: LiveRig) -> None:
    """pause/resume, kick and reset succeed with the documented messages."""
    (p_ok, p_msg), (r_ok, r_msg) = live.responses["simulator/pause"]
    assert p_ok and re.fullmatch(r"paused at tau = \S+", p_msg)
    assert r_ok and re.fullmatch(r"resumed at tau = \S+", r_msg)
    ((k_ok, k_msg),) = live.responses["simulator/kick"]
    assert k_ok and re.fullmatch(r"kicked dpsi \+= 0\.01 at tau = \S+", k_msg)
    ((s_ok, s_msg),) = live.responses["simulator/reset"]
    assert s_ok and re.fullmatch(r"state reset at tau = \S+", s_msg)


def test_nodes_stop_cleanly(live: LiveRig) -> None:
    """SIGINT from the launcher ends every node with exit code 0."""
    assert live.exit_codes == {n: 0 for n in LIVE_NODES}

