"""A recorded rig bag as data: parameters, wind schedule, state rows and analysis outputs.

The analysis is recomputed from the state blocks with
:class:`~seesaw_ros.analysis.stream.StateStream`, block by block, exactly as the live
analysis node runs it, so the numbers equal the live run's. If the bag also holds the
node's ``analysis/events`` and ``analysis/plateaus`` topics, they are compared with the
recomputed payloads (:class:`CrossCheck`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from seesaw_ros.analysis.payload import RECORD_TYPES, record_payload
from seesaw_ros.analysis.records import BoundaryEstimate, OnsetEvent, PlateauReport
from seesaw_ros.analysis.settings import AnalysisSettings
from seesaw_ros.analysis.stream import StateStream
from seesaw_ros.bag.export import STATE_COLUMNS, STATE_MSGTYPE, state_block
from seesaw_ros.bag.reader import Bag, open_bag
from seesaw_ros.errors import BagError, SeesawError
from seesaw_ros.model.parameters import ModelParameters, from_mapping
from seesaw_ros.wind.schedule import WindSchedule

STRING_MSGTYPE = "std_msgs/msg/String"
#: Custom metadata keys the recorder writes (values are JSON texts).
PARAMS_KEY = "seesaw/params"
VARIANT_KEY = "seesaw/variant"
VERSION_KEY = "seesaw/version"
SCHEDULE_KEY = "seesaw/wind_schedule"
NAMESPACE_KEY = "seesaw/namespace"
#: Relative tolerance of the recorded-vs-recomputed check (JSON floats round-trip exactly).
CROSS_CHECK_RTOL = 1e-12


class CrossCheck(NamedTuple):
    """Recorded analysis payloads of one topic against the recomputed ones.

    Attributes:
        topic: the recorded topic.
        recorded: number of recorded payloads.
        recomputed: number of recomputed payloads of the kinds that topic carries.
        mismatches: one line per difference (empty when they agree).
    """

    topic: str
    recorded: int
    recomputed: int
    mismatches: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """Whether the recorded payloads equal the recomputed ones."""
        return not self.mismatches


class RunData(NamedTuple):
    """Everything :func:`load_run` read from one bag.

    Attributes:
        path: the bag path.
        name: a short label (the bag directory name).
        params: model parameters (``seesaw/params``, else the last simulator/status).
        variant: model variant (``seesaw/variant``).
        version: seesaw_ros version of the simulator that ran ('' if not recorded).
        schedule: the wind schedule (``seesaw/wind_schedule``), None if not recorded.
        state_topic: the topic the state blocks came from.
        rows: all state rows (t, psi, psi', w, w', U), blocks concatenated.
        blocks: number of state messages, end markers included.
        end_markers: number of empty blocks (ends of wind schedules).
        runs: number of runs the stream held (see StateStream).
        events: onset transitions, recomputed.
        plateaus: plateau reports, recomputed.
        boundaries: boundary estimates, recomputed.
        cross_checks: recorded analysis topics against the recomputed payloads.
    """

    path: Path
    name: str
    params: ModelParameters
    variant: str
    version: str
    schedule: WindSchedule | None
    state_topic: str
    rows: np.ndarray
    blocks: int
    end_markers: int
    runs: int
    events: tuple[OnsetEvent, ...]
    plateaus: tuple[PlateauReport, ...]
    boundaries: tuple[BoundaryEstimate, ...]
    cross_checks: tuple[CrossCheck, ...]


def _json_metadata(bag: Bag, key: str) -> Any:
    text = bag.custom_metadata.get(key)
    if text is None:
        return None
    try:
        return json.loads(text)
    except ValueError as exc:
        msg = f"{bag.path}: custom metadata {key!r} = {text[:80]!r} is not JSON: {exc}"
        raise BagError(msg) from None


def _last_json(bag: Bag, leaf: str) -> dict[str, Any] | None:
    """The last JSON object recorded on the String topic ``<namespace>/<leaf>``, if any."""
    topic = _topic(bag, leaf, STRING_MSGTYPE, None)
    last = None
    if topic is not None:
        for m in bag.messages(topics=[topic]):
            try:
                payload = json.loads(str(bag.deserialize(m).data))
            except ValueError:
                continue
            if isinstance(payload, dict):
                last = payload
    return last


def recorded_setup(bag: Bag) -> dict[str, Any]:
    """Parameters, variant, version and wind schedule of a rig bag, as recorded.

    Each comes from the bag's custom metadata (``seesaw/params`` ...) or, when that is
    missing (a bag recovered after its recorder was killed before it closed the bag),
    from the last recorded ``simulator/status`` and ``wind/schedule`` messages. Missing
    entries are None.

    Raises:
        BagError: a custom metadata entry is not JSON.
    """
    out = {k: _json_metadata(bag, key) for k, key in (
        ("params", PARAMS_KEY), ("variant", VARIANT_KEY), ("version", VERSION_KEY),
        ("schedule", SCHEDULE_KEY))}
    if out["params"] is None or out["variant"] is None or out["version"] is None:
        status = _last_json(bag, "simulator/status") or {}
        for key in ("params", "variant", "version"):
            if out[key] is None:
                out[key] = status.get(key)
    if out["schedule"] is None:
        out["schedule"] = _last_json(bag, "wind/schedule")
    return out


def _topic(bag: Bag, leaf: str, msgtype: str, explicit: str | None) -> str | None:
    """The bag topic named ``<namespace>/<leaf>`` (or ``explicit``), None if absent."""
    topics = bag.topics
    if explicit is not None:
        if explicit not in topics:
            msg = f"{bag.path}: no topic {explicit!r} (topics: {sorted(topics)})"
            raise BagError(msg)
        candidates = [explicit]
    else:
        ns = bag.custom_metadata.get(NAMESPACE_KEY)
        preferred = f"{ns.rstrip('/')}/{leaf}" if ns is not None else None
        if preferred in topics:
            candidates = [preferred]
        else:
            candidates = sorted(t for t in topics if t == f"/{leaf}" or t.endswith(f"/{leaf}"))
    if not candidates:
        return None
    if len(candidates) > 1:
        msg = (f"{bag.path}: several {leaf!r} topics {candidates}; choose one "
               f"(state_topic=...)")
        raise BagError(msg)
    name = candidates[0]
    if topics[name].msgtype != msgtype:
        msg = f"{bag.path}: topic {name!r} is {topics[name].msgtype}, not {msgtype}"
        raise BagError(msg)
    return name


def _differences(label: str, rec: dict[str, Any], ref: dict[str, Any]) -> list[str]:
    out = []
    for key in sorted(set(rec) | set(ref)):
        a, b = rec.get(key), ref.get(key)
        if isinstance(a, (int, float)) and isinstance(b, (int, float)) \
                and not isinstance(a, bool) and not isinstance(b, bool):
            if not math.isclose(a, b, rel_tol=CROSS_CHECK_RTOL, abs_tol=0.0):
                out.append(f"{label}: {key} recorded {a!r}, recomputed {b!r}")
        elif a != b:
            out.append(f"{label}: {key} recorded {a!r}, recomputed {b!r}")
    return out


def _payload_defaults(kind: object) -> dict[str, Any]:
    """The field defaults of the record type whose payload ``type`` is ``kind``."""
    for cls, name in RECORD_TYPES.items():
        if name == kind:
            return dict(getattr(cls, "_field_defaults", {}))
    return {}


def _cross_check(bag: Bag, topic: str, recomputed: list[dict[str, Any]]) -> CrossCheck:
    recorded = []
    for i, m in enumerate(bag.messages(topics=[topic])):
        text = str(bag.deserialize(m).data)
        try:
            recorded.append(json.loads(text))
        except ValueError:
            msg = f"{bag.path}: {topic} message {i} is not JSON: {text[:80]!r}"
            raise BagError(msg) from None
    bad: list[str] = []
    if len(recorded) != len(recomputed):
        bad.append(f"{len(recorded)} recorded payloads, {len(recomputed)} recomputed")
    for i, (rec, ref) in enumerate(zip(recorded, recomputed)):
        # A field added since the bag was recorded is absent there: it had its default.
        rec = {**_payload_defaults(ref.get("type")), **rec}
        bad += _differences(f"{topic}[{i}] ({ref.get('type')})", rec, ref)
    return CrossCheck(topic, len(recorded), len(recomputed), tuple(bad))


def load_run(path: Path | str, *, settings: AnalysisSettings | None = None,
             state_topic: str | None = None, name: str | None = None) -> RunData:
    """Read a rig bag and recompute its analysis.

    Args:
        path: bag directory or storage file.
        settings: analysis settings of the live run (the defaults when omitted; the bag
            does not record them).
        state_topic: the state topic; by default ``<seesaw/namespace>/state`` or the
            one topic named ``.../state``.
        name: label of the run; the bag's directory name when omitted.

    Raises:
        BagError: the bag is unreadable, has neither ``seesaw/params`` nor a recorded
            ``simulator/status`` with params, lacks a state topic, or a message does not
            decode as the rig's layout.
        ParameterError: the recorded parameters are invalid.
    """
    path = Path(path)
    with open_bag(path) as bag:
        setup = recorded_setup(bag)
        raw = setup["params"]
        if raw is None:
            msg = (f"{bag.path}: no model parameters: custom metadata {PARAMS_KEY!r} is "
                   "missing and no simulator/status message with params was recorded; "
                   "record the rig's topics while its simulator runs")
            raise BagError(msg)
        if not isinstance(raw, dict):
            msg = f"{bag.path}: recorded parameters ({PARAMS_KEY}) are not a JSON object"
            raise BagError(msg)
        params = from_mapping(raw)
        variant = setup["variant"] or "full"
        if not isinstance(variant, str):
            msg = f"{bag.path}: recorded variant ({VARIANT_KEY}) = {variant!r} is not a string"
            raise BagError(msg)
        version = str(setup["version"] or "")
        sched_raw = setup["schedule"]
        try:
            schedule = WindSchedule.from_dict(sched_raw) if sched_raw is not None else None
        except SeesawError as exc:
            msg = f"{bag.path}: recorded wind schedule ({SCHEDULE_KEY}) is not one: {exc}"
            raise BagError(msg) from None
        topic = _topic(bag, "state", STATE_MSGTYPE, state_topic)
        if topic is None:
            msg = f"{bag.path}: no state topic (topics: {sorted(bag.topics)})"
            raise BagError(msg)
        stream = StateStream(settings)
        outputs = []
        parts: list[np.ndarray] = []
        blocks = markers = 0
        for i, m in enumerate(bag.messages(topics=[topic])):
            where = f"{bag.path}: {topic} message {i} at {m.timestamp_ns} ns"
            cols, block = state_block(bag.deserialize(m), where=where)
            if block.shape[0] and cols != STATE_COLUMNS:
                msg = f"{where}: columns {cols} are not {STATE_COLUMNS}"
                raise BagError(msg)
            blocks += 1
            markers += block.shape[0] == 0
            if block.shape[0]:
                parts.append(block)
            outputs += stream.feed(block)
        outputs += stream.finish()
        if not parts:
            msg = f"{bag.path}: topic {topic!r} holds no state samples"
            raise BagError(msg)
        events = tuple(o for o in outputs if isinstance(o, OnsetEvent))
        plateaus = tuple(o for o in outputs if isinstance(o, PlateauReport))
        boundaries = tuple(o for o in outputs if isinstance(o, BoundaryEstimate))
        checks = []
        for leaf, kinds in (("analysis/events", (OnsetEvent, BoundaryEstimate)),
                            ("analysis/plateaus", (PlateauReport,))):
            rec_topic = _topic(bag, leaf, STRING_MSGTYPE, None)
            if rec_topic is not None:
                ref = [record_payload(o) for o in outputs if isinstance(o, kinds)]
                checks.append(_cross_check(bag, rec_topic, ref))
    return RunData(
        path=path, name=name or (path.stem if path.is_file() else path.name), params=params,
        variant=variant, version=version, schedule=schedule, state_topic=topic,
        rows=np.concatenate(parts), blocks=blocks, end_markers=markers, runs=stream.runs,
        events=events, plateaus=plateaus, boundaries=boundaries, cross_checks=tuple(checks))
