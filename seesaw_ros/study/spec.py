"""Study files: a base experiment and a grid (or list) of overrides, validated up front.

A study names a base experiment (a shipped name or a file) and the runs made from it: a
cartesian ``grid`` of axes, or an explicit list of ``runs``, each a mapping of override
keys to values, plus ``fixed`` overrides for every run. An override key is a model
parameter (``Q``, ``beta2``, ``eta7``: names and aliases of
:mod:`seesaw_ros.model.parameters`), a key of the base experiment's wind profile
(``dwell``, ``seed``), or a dotted path into the experiment file (``wind.profile.u_hi``,
``model.variant``, ``analysis.amplitude_on``). Every run is built into an
:class:`~seesaw_ros.experiments.spec.ExperimentSpec` when the study is loaded, so a bad
value fails before any rig starts, naming the study file, the run and the key.
No ROS here.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from itertools import product
from pathlib import Path
from typing import Any

from seesaw_ros.errors import ExperimentError, ParameterError, StudyError
from seesaw_ros.experiments.spec import (
    SUFFIXES,
    ExperimentSpec,
    _parse_yaml,
    experiment_path,
    named_file,
    spec_from_dict,
    yaml_stems,
)
from seesaw_ros.model.parameters import KEYS, canonical_name
from seesaw_ros.textfile import read_text_file

#: Directory of the shipped study files.
STUDIES_DIR = Path(__file__).resolve().parent.parent / "experiments" / "studies"
TOP_KEYS = ("description", "experiment", "grid", "runs", "fixed", "timeout")
#: Largest number of runs a study may hold (a typo in a range should not plan 10^6 runs).
MAX_RUNS = 10_000
#: Keys of a range axis: ``{from: 1.0, to: 1.04, num: 5}`` (both ends included).
RANGE_KEYS = ("from", "to", "num")


@dataclass(frozen=True)
class StudyRun:
    """One run of a study.

    Attributes:
        index: position in the study (0-based).
        run_id: ``r<index>-<hash of the overrides>``; a finished run is found by it.
        overrides: the study's values of this run, keyed as written in the study file.
        spec: the base experiment with the overrides applied, validated.
    """

    index: int
    run_id: str
    overrides: Mapping[str, Any]
    spec: ExperimentSpec

    def label(self) -> str:
        """``Q = 1.01, beta2 = 0.03`` (the overrides, for progress lines and errors)."""
        return ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                         for k, v in self.overrides.items()) or "(base experiment)"


@dataclass(frozen=True)
class Study:
    """A validated study.

    Attributes:
        name: the file stem.
        description: what the study shows.
        source: the study file.
        base: the base experiment as loaded.
        axes: the study's axes in order (grid axes, or the keys of the run list in their
            first-seen order); the first two are the axes of the stability map plot.
        paths: each axis's dotted path in the experiment file.
        runs: every run.
        timeout: wall seconds a run may take.
    """

    name: str
    description: str
    source: Path
    base: ExperimentSpec
    axes: tuple[str, ...]
    paths: Mapping[str, str]
    runs: tuple[StudyRun, ...]
    timeout: float = 600.0

    def fingerprint(self) -> str:
        """A hash of the base experiment and every run's overrides (resume checks it)."""
        base = self.base.to_dict()
        base.pop("source", None)
        doc = {"base": base, "runs": [r.run_id for r in self.runs]}
        return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"name": self.name, "description": self.description,
                "source": str(self.source), "experiment": self.base.name,
                "axes": list(self.axes), "paths": dict(self.paths), "timeout": self.timeout,
                "fingerprint": self.fingerprint(),
                "runs": [{"index": r.index, "id": r.run_id, "overrides": dict(r.overrides)}
                         for r in self.runs]}


def list_studies() -> tuple[str, ...]:
    """Names of the shipped studies, sorted."""
    return yaml_stems(STUDIES_DIR)


def study_path(name_or_path: str | Path) -> Path:
    """The file of a shipped study name, or ``name_or_path`` itself if it is a file.

    Raises:
        StudyError: neither a shipped name nor an existing file.
    """
    return named_file(name_or_path, STUDIES_DIR, kind="study", shipped=list_studies,
                      error=StudyError)


def load_study(name_or_path: str | Path) -> Study:
    """Read and validate a study and every run it makes.

    Raises:
        StudyError: the file is missing or not YAML, a key is unknown or invalid, or a
            run's experiment is invalid; the message names the study file, the run and
            the key.
    """
    path = study_path(name_or_path)
    label = path.name
    text = read_text_file(path, what=f"{label}: study file", error=StudyError)
    try:
        data = _parse_yaml(label, text)
    except ExperimentError as exc:
        raise StudyError(str(exc)) from None
    return study_from_dict(data, name=path.stem, source=path)


def study_from_dict(data: Any, *, name: str, source: Path) -> Study:
    """Validated study from the mapping a study file holds.

    Raises:
        StudyError: naming ``source``'s file name, the run and the key.
    """
    label = source.name
    top = _mapping(label, "the file", data)
    for key in top:
        if key not in TOP_KEYS:
            raise StudyError(f"{label}: {key} is not a known key (allowed: "
                             f"{', '.join(TOP_KEYS)})")
    for key in ("description", "experiment"):
        if key not in top:
            raise StudyError(f"{label}: {key} is required")
    description = top["description"]
    if not isinstance(description, str) or not description.strip():
        raise StudyError(f"{label}: description must be a non-empty string, got "
                         f"{description!r}")
    if ("grid" in top) == ("runs" in top):
        raise StudyError(f"{label}: give either grid (a cartesian product of axes) or runs "
                         "(a list of overrides), not both and not neither")
    timeout = top.get("timeout", 600.0)
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) \
            or not math.isfinite(timeout) or timeout <= 0:
        raise StudyError(f"{label}: timeout must be a number of seconds > 0, got {timeout!r}")
    base_spec, base_data = _base(label, source, top["experiment"])
    fixed = _mapping(label, "fixed", top.get("fixed", {}))
    if "grid" in top:
        axes, combos = _grid(label, top["grid"])
    else:
        axes, combos = _run_list(label, top["runs"])
    if len(combos) > MAX_RUNS:
        raise StudyError(f"{label}: {len(combos)} runs is more than {MAX_RUNS}; use a "
                         "coarser grid")
    clash = sorted(set(fixed) & set(axes))
    if clash:
        raise StudyError(f"{label}: fixed.{clash[0]} is also a study axis; give it once")
    paths = {k: override_path(label, k, base_data, where=w)
             for w, keys in (("fixed", fixed), ("grid" if "grid" in top else "runs", axes))
             for k in keys}
    dup = _duplicate_paths(paths)
    if dup:
        raise StudyError(f"{label}: {dup[0]} and {dup[1]} set the same key "
                         f"{paths[dup[0]]}; give it once")
    runs = []
    seen: dict[str, int] = {}
    for i, combo in enumerate(combos):
        values = {**fixed, **combo}
        doc = copy.deepcopy(base_data)
        for key, value in values.items():
            try:
                _set_path(doc, paths[key], value)
            except StudyError as exc:
                raise StudyError(f"{label}: {key}: {exc}") from None
        overrides = {k: combo[k] for k in axes if k in combo}
        run_id = run_identifier(i, {paths[k]: v for k, v in values.items()})
        shown = StudyRun(i, run_id, overrides, base_spec).label()
        try:
            spec = spec_from_dict(doc, name=f"{name}-{run_id}", source=base_spec.source)
        except ExperimentError as exc:
            raise StudyError(f"{label}: run {i} ({shown}): {exc}") from None
        key = json.dumps(spec.to_dict() | {"name": "", "source": ""}, sort_keys=True)
        if key in seen:
            raise StudyError(f"{label}: run {i} ({shown}) is the same experiment as run "
                             f"{seen[key]}; remove one")
        seen[key] = i
        runs.append(StudyRun(i, run_id, overrides, spec))
    return Study(name=name, description=" ".join(description.split()), source=source,
                 base=base_spec, axes=tuple(axes), paths=paths, runs=tuple(runs),
                 timeout=float(timeout))


def run_identifier(index: int, values: Mapping[str, Any]) -> str:
    """``r<index>-<8 hex digits of the values>``, stable across runs of the coordinator."""
    digest = hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()[:8]
    return f"r{index:04d}-{digest}"


def override_path(label: str, key: Any, base: Mapping[str, Any], *, where: str) -> str:
    """The dotted path in the experiment file that the study key ``key`` sets.

    Raises:
        StudyError: ``key`` is not a string, or neither a model parameter, nor a key of
            the base wind profile, nor a dotted path.
    """
    if not isinstance(key, str) or not key:
        raise StudyError(f"{label}: {where}: keys must be non-empty strings, got {key!r}")
    if "." in key:
        parts = key.split(".")
        if any(not p for p in parts):
            raise StudyError(f"{label}: {where}.{key}: empty part in the dotted path")
        return key
    try:
        return f"model.overrides.{canonical_name(key)}"
    except ParameterError:
        pass
    profile = (base.get("wind") or {}).get("profile") or {}
    if key == "seed" or (isinstance(profile, Mapping) and key in profile):
        return f"wind.profile.{key}"
    keys = ", ".join(k for k in profile if k != "type") if isinstance(profile, Mapping) else ""
    msg = (f"{label}: {where}.{key} is not a model parameter ({', '.join(KEYS)}, or an "
           f"alias such as Q), not a key of the base wind profile ({keys or 'none'}) and "
           "not a dotted path such as wind.profile.dwell or model.variant")
    raise StudyError(msg)


# --- the parts -------------------------------------------------------------------------

def _mapping(label: str, where: str, value: Any) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise StudyError(f"{label}: {where} must be a mapping, got {_show(value)}")
    return dict(value)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:57]}..."


def _base(label: str, source: Path, value: Any) -> tuple[ExperimentSpec, dict[str, Any]]:
    """The base experiment's spec and its raw mapping (a path is relative to the study)."""
    if isinstance(value, Mapping):  # the experiment written out in the study file
        try:
            spec = spec_from_dict(value, name=f"{source.stem}-base", source=source)
        except ExperimentError as exc:
            msg = str(exc).replace(f"{label}: ", f"{label}: experiment.", 1)
            raise StudyError(msg) from None
        return spec, copy.deepcopy(dict(value))
    if not isinstance(value, str) or not value:
        raise StudyError(f"{label}: experiment must be a shipped experiment name, a file "
                         f"path or an experiment mapping, got {_show(value)}")
    candidate = source.parent / value
    target: str | Path = candidate if (Path(value).suffix in SUFFIXES
                                       and candidate.is_file()) else value
    try:
        path = experiment_path(target)
        text = read_text_file(path, what=f"{path.name}: experiment file", error=ExperimentError)
        data = _parse_yaml(path.name, text)
        spec = spec_from_dict(data, name=path.stem, source=path)
    except ExperimentError as exc:
        raise StudyError(f"{label}: experiment: {exc}") from None
    return spec, data


def _values(label: str, where: str, value: Any) -> list[Any]:
    """An axis: a non-empty list of distinct scalars, or a ``{from, to, num}`` range."""
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - set(RANGE_KEYS))
        missing = [k for k in RANGE_KEYS if k not in value]
        if unknown or missing:
            raise StudyError(f"{label}: {where}: a range needs exactly from, to, num "
                             f"(got {', '.join(map(str, value))})")
        lo, hi, num = value["from"], value["to"], value["num"]
        for k, v in (("from", lo), ("to", hi)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise StudyError(f"{label}: {where}.{k} must be a finite number, got {v!r}")
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise StudyError(f"{label}: {where}.num must be an integer >= 1, got {num!r}")
        if num == 1:
            if lo != hi:
                raise StudyError(f"{label}: {where}: num = 1 needs from = to, got {lo} and {hi}")
            return [float(lo)]
        if lo == hi:
            raise StudyError(f"{label}: {where}: from = to = {lo} with num = {num} repeats "
                             "one value")
        step = (hi - lo) / (num - 1)
        return [round(lo + k * step, 12) for k in range(num)]
    if not isinstance(value, list) or not value:
        raise StudyError(f"{label}: {where} must be a non-empty list of values or a range "
                         f"{{from, to, num}}, got {_show(value)}")
    for v in value:
        if isinstance(v, (Mapping, list)) or v is None:
            raise StudyError(f"{label}: {where}: each value must be a number or a word, "
                             f"got {_show(v)}")
    if len({json.dumps(v) for v in value}) != len(value):
        raise StudyError(f"{label}: {where} lists a value twice: {_show(value)}")
    return list(value)


def _grid(label: str, value: Any) -> tuple[list[str], list[dict[str, Any]]]:
    grid = _mapping(label, "grid", value)
    if not grid:
        raise StudyError(f"{label}: grid must name at least one axis")
    axes = [str(k) for k in grid]
    columns = [_values(label, f"grid.{k}", v) for k, v in grid.items()]
    return axes, [dict(zip(axes, combo)) for combo in product(*columns)]


def _run_list(label: str, value: Any) -> tuple[list[str], list[dict[str, Any]]]:
    if not isinstance(value, list) or not value:
        raise StudyError(f"{label}: runs must be a non-empty list of mappings, got "
                         f"{_show(value)}")
    axes: list[str] = []
    combos = []
    for i, item in enumerate(value):
        run = _mapping(label, f"runs[{i}]", item)
        for k, v in run.items():
            if isinstance(v, (Mapping, list)) or v is None:
                raise StudyError(f"{label}: runs[{i}].{k} must be a number or a word, got "
                                 f"{_show(v)}")
            if k not in axes:
                axes.append(str(k))
        combos.append(run)
    return axes, combos


def _duplicate_paths(paths: Mapping[str, str]) -> tuple[str, str] | None:
    seen: dict[str, str] = {}
    for key, path in paths.items():
        norm = path
        if path.startswith("model.overrides."):
            try:
                norm = "model.overrides." + canonical_name(path.rsplit(".", 1)[1])
            except ParameterError:
                pass
        if norm in seen:
            return seen[norm], key
        seen[norm] = key
    return None


def _set_path(doc: dict[str, Any], path: str, value: Any) -> None:
    """Set ``doc[a][b][c] = value`` for ``a.b.c``, creating mappings on the way."""
    parts = path.split(".")
    if parts[:2] == ["model", "overrides"] and len(parts) == 3:
        # One spelling per field: Q over a base's q replaces it, not both.
        overrides = (doc.get("model") or {}).get("overrides")
        if isinstance(overrides, dict):
            for k in list(overrides):
                try:
                    same = canonical_name(k) == canonical_name(parts[2])
                except ParameterError:
                    same = False
                if same:
                    del overrides[k]
    node = doc
    for i, part in enumerate(parts[:-1]):
        child = node.get(part)
        if child is None:
            child = node[part] = {}
        elif not isinstance(child, dict):
            where = ".".join(parts[:i + 1])
            raise StudyError(f"{where} is not a mapping in the base experiment; cannot set "
                             f"{path}")
        node = child
    node[parts[-1]] = value
