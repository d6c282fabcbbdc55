"""Stress: the whole rig at full speed for 20+ wall seconds, recorded without losing a message.

The simulator runs at ``real_time_factor`` 0 under a constant wind (a schedule with no
end) and the recorder records every rig topic. After the run the simulator is paused, so
its data topics stop, and the counts are compared topic by topic: what each publisher
says it sent, what the recorder says it received, and what the bag holds.

The analysis node is not part of this rig: on a 2-core machine it processes fewer state
samples per second than the simulator produces at full speed, falls more than the
state queue depth (1000 blocks) behind and loses blocks itself, and its backlog takes
longer to drain than this test may run.
"""

from __future__ import annotations

import time

import pytest

from seesaw_ros.launcher import Rig

from .rig import namespace

pytestmark = [pytest.mark.ros, pytest.mark.slow]

RUN_WALL_S = 20.0
CONSTANT = {"type": "constant", "u": 1.5, "kick": 0.01}
SIM_TOPICS = ("state", "simulator/wind", "/clock", "joint_states", "wind/applied")
WIND_TOPICS = ("wind/schedule", "wind/status", "wind/progress")
#: Best-effort by contract (ROS convention for /clock; joint_states is a live view): DDS
#: may drop them on the way, no subscriber can recover that, so only counted.
BEST_EFFORT = ("/clock", "joint_states")


def _contract_name(recorded: str, ns: str) -> str:
    if recorded == f"{ns}/clock":
        return "/clock"
    return recorded[len(ns) + 1:] if recorded.startswith(ns + "/") else recorded


def test_full_speed_rig_for_20_s_loses_no_message(tmp_path):
    """sent == received == in the bag, for every reliable topic whose publisher counts.

    ``simulator/status``, ``recorder/status`` and ``/diagnostics`` keep coming at 1 Hz
    while the nodes stop, so they are checked in the bag only as present; every data
    topic is exact.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from std_srvs.srv import SetBool

    from seesaw_ros.bag import open_bag
    from seesaw_ros.nodes.client import RigClient
    from seesaw_ros.nodes.common import topic_qos

    bag = tmp_path / "bag"
    ns = namespace()
    rig = Rig(nodes=("recorder", "simulator", "wind"), namespace=ns,
              parameters={"recorder": {"output": str(bag)},
                          "simulator": {"variant": "no_absorber", "real_time_factor": 0.0}},
              log_dir=tmp_path / "logs")
    rig.start()
    try:
        with RigClient(ns) as c:
            recorder = c.recorder
            diag: dict[str, dict[str, str]] = {}

            def on_diag(m: DiagnosticArray) -> None:
                for s in m.status:
                    diag[s.name.rsplit("/", 1)[-1]] = {kv.key: kv.value for kv in s.values}

            c.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag,
                                       topic_qos("/diagnostics"))
            assert c.spin_until(lambda: c.node.count_subscribers("state") >= 1, 20.0)
            answer = c.send({"action": "start", "name": "stress", "profile": CONSTANT},
                            timeout=30)
            assert answer["accepted"], answer
            t0 = time.monotonic()
            c.spin_until(lambda: False, RUN_WALL_S)
            wall = time.monotonic() - t0
            pause = c.node.create_client(SetBool, "simulator/pause")
            assert pause.wait_for_service(timeout_sec=10.0)
            future = pause.call_async(SetBool.Request(data=True))
            assert c.spin_until(future.done, 10.0) and future.result().success
            assert c.spin_until(lambda: (c.sim_status or {}).get("state") == "paused", 10.0)
            sim_sent = dict(c.sim_status["sent"])

            # The recorder has every state block and its counts stand still (it may still
            # be taking queued messages of other topics).
            def settled() -> bool:
                return (len(recorder) >= 3 and recorder[-1]["received"] == recorder[-3]["received"]
                        and recorder[-1]["received"]["state"] >= sim_sent["state"])

            # The recorder can be slower than the simulator at full speed: its DDS reader
            # acknowledges a block on receipt (so the simulator's wait for acknowledgments
            # keeps none from being lost), and the blocks it has not written yet wait in
            # its keep-all history. Wait while that drains, 10 s without progress at most.
            seen = -1
            while not settled():
                now = recorder[-1]["received"]["state"] if recorder else 0
                if now == seen:
                    break
                seen = now
                c.spin_until(settled, 10.0)
            received = dict(recorder[-1]["received"])
            wind_sent = {k[len("sent/"):]: int(v) for k, v in diag["seesaw_wind"].items()
                         if k.startswith("sent/")}
            waits = diag.get("seesaw_simulator", {}).get("waits/acknowledgment")
    finally:
        codes = rig.stop()
    assert all(code == 0 for code in codes.values()), codes
    with open_bag(bag) as b:
        in_bag: dict[str, int] = {}
        for m in b:
            name = _contract_name(m.topic, ns)
            in_bag[name] = in_bag.get(name, 0) + 1
    sent = {**{k: sim_sent[k] for k in SIM_TOPICS}, **{k: wind_sent[k] for k in WIND_TOPICS}}
    report = {k: (sent[k], received.get(k), in_bag.get(k, 0)) for k in sent}
    print(f"stress: {wall:.1f} s wall, {sim_sent['state']} state blocks, the simulator "
          f"waited for acknowledgments {waits} times; "
          f"(sent, recorder received, in bag): {report}")
    assert sim_sent["state"] > 100, report  # it did run at speed
    assert all(report[k][1] == report[k][2] for k in report), report  # received -> bag
    lost = {k: v for k, v in report.items() if k not in BEST_EFFORT and not v[0] == v[1]}
    assert not lost, f"reliable topics lost messages (sent, recorder received, in bag): {lost}"
    for k in BEST_EFFORT:
        assert 0 < report[k][1] <= report[k][0], (k, report[k])
    for name in ("simulator/status", "recorder/status", "/diagnostics"):
        assert in_bag.get(name, 0) >= 1, (name, in_bag)
