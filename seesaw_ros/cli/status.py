"""``seesaw-rig status``: a running rig's nodes, wind, amplitude, state and events.

The report is gathered by a :class:`~seesaw_ros.nodes.client.RigClient` and printed as
readable lines or as JSON; ``--follow`` keeps it up to date, redrawn in place on a
terminal and appended as plain snapshots otherwise.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from typing import IO, Any

from seesaw_ros.node_parameters import NODE_NAMES

#: Events shown at most in a report.
EVENTS_SHOWN = 5
_RIG_NODES = frozenset(NODE_NAMES.values())


def rig_nodes(client: Any, namespace: str) -> tuple[list[str], list[str]]:
    """(rig nodes, other nodes) in ``namespace``, as full names; the client is in neither."""
    own = (client.node.get_namespace(), client.node.get_name())
    rig: list[str] = []
    other: list[str] = []
    for ns, name in client.node_names():
        if ns != namespace or (ns, name) == own:
            continue
        (rig if name in _RIG_NODES else other).append(f"{ns.rstrip('/')}/{name}")
    return sorted(rig), sorted(other)


def gather(client: Any, namespace: str, timeout: float) -> dict[str, Any]:
    """The report, once the latched data is in and the node list stopped growing.

    The estimate is waited for only while the simulator runs: it is not latched, so an
    idle rig sends none. Discovery of the node list can trail the latched status
    messages, so the graph must be unchanged for a second, two discovery announcement
    periods of the rig's DDS profile (or ``timeout`` seconds pass).
    """
    deadline = time.monotonic() + timeout

    def data_in() -> bool:
        sim = client.sim_status
        return sim is not None and (client.estimate is not None or sim["state"] != "running")

    client.spin_until(data_in, timeout)
    seen, stable_since = rig_nodes(client, namespace), time.monotonic()
    while time.monotonic() < deadline and time.monotonic() - stable_since < 1.0:
        client.spin_until(lambda: False, 0.1)
        now = rig_nodes(client, namespace)
        if now != seen:
            seen, stable_since = now, time.monotonic()
    return report(client, namespace, seen)


def report(client: Any, namespace: str,
           nodes: tuple[list[str], list[str]] | None = None) -> dict[str, Any]:
    """What the client knows now, as a JSON-ready mapping."""
    rig, other = nodes if nodes is not None else rig_nodes(client, namespace)
    return {"namespace": namespace, "nodes": rig, "other_nodes": other,
            "simulator": client.sim_status, "analysis": client.estimate,
            "wind": client.progress[-1] if client.progress else None,
            "prediction": next((m for m in reversed(client.predictions)
                                if m["type"] == "prediction"), None),
            "events": client.events[-EVENTS_SHOWN:]}


def _g(x: Any, spec: str = ".6g") -> str:
    return format(x, spec) if isinstance(x, (int, float)) and not isinstance(x, bool) else "?"


def event_line(ev: dict[str, Any]) -> str:
    """One readable line for an ``analysis/events`` payload (its JSON if of unknown shape)."""
    kind = ev.get("type")
    if kind == "transition":
        amp = ev.get("amplitude")
        tail = f" (amplitude {_g(amp, '.4g')})" if amp is not None else ""
        return (f"tau {_g(ev.get('t'))}, U = {_g(ev.get('u'))}: {ev.get('previous')} -> "
                f"{ev.get('kind')}{tail}")
    if kind == "boundary":
        err = ev.get("u_stderr")
        pm = f" +- {_g(err, '.2g')}" if err is not None else ""
        return (f"tau {_g(ev.get('t'))}: {ev.get('kind')} boundary U = {_g(ev.get('u'))}{pm} "
                f"({ev.get('direction')} leg, bracket {_g(ev.get('u_lo'))}.."
                f"{_g(ev.get('u_hi'))}, {ev.get('method')})")
    return json.dumps(ev)


def wind_line(ev: dict[str, Any]) -> str:
    """The last ``wind/progress`` event as one line."""
    name = f" {ev['name']!r}" if ev.get("name") else ""
    what = ev.get("event")
    if what == "level":
        index = ev.get("index")
        level = index + 1 if isinstance(index, int) else "?"
        return (f"experiment{name}: level {level}/{_g(ev.get('levels'), 'd')}, "
                f"U = {_g(ev.get('u'))} ({ev.get('leg')}) since tau = {_g(ev.get('t'))}")
    return f"experiment{name}: {what} at tau = {_g(ev.get('t'))}"


def format_report(rep: dict[str, Any]) -> list[str]:
    """The report as readable lines."""
    ns = rep["namespace"]
    if not rep["nodes"]:
        return [f"no rig nodes found in namespace {ns}"]
    lines = [f"rig {ns}: nodes {', '.join(rep['nodes'])}"]
    if rep["other_nodes"]:
        lines.append(f"  other nodes: {', '.join(rep['other_nodes'])}")
    sim = rep["simulator"]
    if sim:
        lines.append(f"  simulator: {sim['state']}, tau = {sim['t']:.6g}, U = {sim['u']:.6g}, "
                     f"variant {sim['variant']}")
    if rep["wind"]:
        lines.append(f"  wind: {wind_line(rep['wind'])}")
    est = rep["analysis"]
    if est:
        from seesaw_ros.analysis import OnsetState

        lines.append(f"  analysis: amplitude {est['amplitude']:.4g}, frequency "
                     f"{est['frequency']:.5g}, growth rate {est['growth_rate']:.3g}, state "
                     f"{list(OnsetState)[int(est['state'])].value}")
    if rep.get("prediction"):
        from seesaw_ros.analysis.modal_stream import prediction_text

        lines.append(f"  prediction: {prediction_text(rep['prediction'])}")
    lines += [f"  event: {event_line(ev)}" for ev in rep["events"]]
    return lines


def follow(client: Any, namespace: str, *, interval: float, timeout: float, as_json: bool,
           stop: Any, out: IO[str] | None = None) -> None:
    """Print the report every ``interval`` seconds until ``stop.requested``.

    On a terminal each report replaces the last (ANSI cursor-up and clear, lines cut to the
    terminal's width so none wraps); otherwise, and with ``as_json`` (one JSON object per
    line), each is appended, plain, after a ``--- HH:MM:SS`` line.
    """
    out = out or sys.stdout
    redraw = out.isatty() and not as_json
    shown = 0
    rep = gather(client, namespace, timeout)
    while not stop.requested:
        if as_json:
            out.write(json.dumps(rep) + "\n")
        elif redraw:
            width = shutil.get_terminal_size().columns
            lines = [ln[:width] for ln in format_report(rep)]
            out.write((f"\x1b[{shown}F\x1b[J" if shown else "") + "\n".join(lines) + "\n")
            shown = len(lines)
        else:
            out.write(f"--- {time.strftime('%H:%M:%S')}\n" + "\n".join(format_report(rep))
                      + "\n")
        out.flush()
        client.spin_until(lambda: stop.requested, interval)
        rep = report(client, namespace)
