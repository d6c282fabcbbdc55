"""Parameter studies on real rigs: the runs fan out over two local rigs, a rig killed
mid-study has its run retried on the other, each bag is the core's exact trajectory, and
an interrupted study resumes without redoing its finished runs."""

from __future__ import annotations

import json
import signal
import threading
import time
import uuid

import numpy as np
import pytest

from seesaw_ros.compare.load import load_run
from seesaw_ros.launcher import Rig
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.study.coordinator import Coordinator, StudyInterrupted
from seesaw_ros.study.spec import load_study
from seesaw_ros.wind.commands import command_schedule, parse_command

pytestmark = pytest.mark.ros

BASE = """\
description: A short staircase across the first onset near U = 4 (study tests).
model:
  preset: paper-q1022
wind:
  profile: {type: staircase, u_start: 3.5, u_stop: 5.5, step: 0.5, dwell: 2000, kick: 0.001}
"""


def _files(tmp_path, grid: str):
    (tmp_path / "short.yaml").write_text(BASE, encoding="utf-8")
    path = tmp_path / "study.yaml"
    path.write_text(f"description: test study\nexperiment: short.yaml\n{grid}",
                    encoding="utf-8")
    return path


def _core_rows(spec) -> np.ndarray:
    """The experiment integrated by the core alone, from t = 0 on a fresh state."""
    cmd = parse_command(json.dumps(spec.command()))
    sim = Simulator(spec.params, variant=spec.variant,
                    schedule=command_schedule(cmd, t0=0.0, u_now=0.0))
    return sim.advance(round(spec.profile.duration * sim.options.sample_rate)).samples


def test_fan_out_a_killed_rig_an_interrupted_study_and_its_resumption(tmp_path):
    """One study, two sessions. The first: two local rigs, one killed in its first run
    (the run goes to the other rig), stopped in the retried run's attempt there. The
    second resumes on a rig it discovers: the finished runs are kept byte for byte, the
    interrupted one is run."""
    study = load_study(_files(tmp_path, "grid:\n  Q: [1.0, 1.022]\n  beta2: [0.028, 0.03]\n"))
    out = tmp_path / "out"
    lines: list[str] = []
    killed: list[str] = []
    stop = threading.Event()

    def later(seconds: float, action) -> None:
        threading.Thread(target=lambda: (time.sleep(seconds), action()), daemon=True).start()

    def on_line(text: str) -> None:
        lines.append(f"{time.monotonic() - t0:6.2f} {text}")
        first = coord.pool[0]
        if not killed and f"started on {first.namespace}" in text:
            killed.append(text.split("] ")[1].split()[0])  # the run id
            # Into the run (under load perhaps still its set-up): the rig is lost.
            later(0.6, lambda: first.rig.procs["simulator"].send_signal(signal.SIGKILL))
        if sum("started on" in ln for ln in lines) == 5 and "started on" in text:
            later(0.3, stop.set)  # the retried run's attempt on the other rig

    # Paced at 8000 tau/s, a run (10000 tau) lasts 1.25 s: the kill and the stop land
    # inside one.
    coord = Coordinator(study, out, local_rigs=2, retries=2, workers=0, on_line=on_line,
                        stop_requested=stop.is_set,
                        simulator_settings={"real_time_factor": 8000.0})
    t0 = time.monotonic()
    with pytest.raises(StudyInterrupted, match="rerun the same command to resume"):
        coord.run()
    ns0, ns1 = (p.namespace for p in coord.pool)
    assert [p.alive for p in coord.pool] == [False, True], lines
    assert any(f"rig {ns0} retired: rig {ns0}: simulator killed by SIGKILL" in ln
               for ln in lines), lines
    (lost,) = killed
    finished = {p.parent.name: p.read_text() for p in out.glob("runs/*/run.json")}
    assert sorted(finished) == sorted(r.run_id for r in study.runs if r.run_id != lost), lines
    # The interrupted run is not done, and its attempts are kept for the resumption.
    half = json.loads((out / "table.json").read_text())
    assert {r["run"]: r["status"] for r in half["rows"]}[lost] == "pending"

    lines.clear()
    # The second session runs on a rig it finds on the graph, as one started elsewhere
    # with 'seesaw-rig up --namespace ...' (here localhost, like everything in tests).
    lab = Rig(nodes=("simulator", "wind"), namespace=f"/lab_{uuid.uuid4().hex[:6]}",
              log_dir=tmp_path / "lab")
    lab.start()
    try:
        again = Coordinator(study, out, local_rigs=0, discover=f"{lab.namespace[1:]}*",
                            workers=0, on_line=on_line)
        t0 = time.monotonic()
        summary = again.run()
    finally:
        codes = lab.stop()
    assert codes == {"simulator": 0, "wind": 0}
    assert [(r["namespace"], r["local"]) for r in summary["rigs"]] == [(lab.namespace, False)]
    assert (summary["done"], summary["kept"], summary["failed"]) == (4, 3, 0)
    for run_id, text in finished.items():  # not redone: the same record, byte for byte
        assert (out / "runs" / run_id / "run.json").read_text() == text
    record = json.loads((out / "runs" / lost / "run.json").read_text())
    # Reported, not dropped: the lost attempt, the interrupted one, the one that finished.
    assert [(a["rig"], a["status"]) for a in record["attempts"]] == [
        (ns0, "rig_lost"), (ns1, "interrupted"), (lab.namespace, "completed")]
    rows = {r["run"]: r for r in json.loads((out / "table.json").read_text())["rows"]}
    assert rows[lost]["attempts"] == 3
    assert rows[lost]["error"].startswith(f"rig {ns0}: simulator killed by SIGKILL")

    for run in study.runs:
        row = rows[run.run_id]
        assert (row["Q"], row["beta2"]) == (run.overrides["Q"], run.overrides["beta2"])
        assert row["status"] == "completed" and row["tau_run"] == pytest.approx(10000.0)
        # Onsets where the linear theory has its first boundary inside the staircase.
        assert (row["first_onset_u"] is None) == (row["linear_first_u"] > 5.5), row
        assert row["verdict_linear"] == "agrees", row
        # Every run, whatever rig and sim time it ran at, is the core's trajectory.
        bag = load_run(out / "runs" / run.run_id / "bag")
        core = _core_rows(run.spec)
        assert bag.params == run.spec.params
        assert bag.rows.shape == core.shape
        assert np.array_equal(bag.rows[:, 1:], core[:, 1:]), (run.run_id, bag.rows[0, 0])
    csv_lines = (out / "table.csv").read_text().splitlines()
    assert csv_lines[0].startswith("Q,beta2,run,status,attempts,rig,")
    assert len(csv_lines) == 5
