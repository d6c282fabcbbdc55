"""Named experiments: a YAML file declaring model, wind, analysis and recording, validated.

The schema is in ``README.md`` next to this module. Every error is an
:class:`~seesaw_ros.errors.ExperimentError` whose message starts with the file name and
names the key path, e.g. ``restabilization.yaml: wind.profile.dwell must be > 0 tau``.
No ROS here.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from seesaw_ros.analysis.settings import AnalysisSettings
from seesaw_ros.errors import (
    AnalysisError, ExperimentError, ParameterError, SeesawError, TheoryError, WindSpecError,
)
from seesaw_ros.model.options import STATE_KEYS, VARIANTS
from seesaw_ros.model.parameters import PRESETS, ModelParameters, from_mapping
from seesaw_ros.textfile import read_text_file
from seesaw_ros.wind.commands import parse_initial
from seesaw_ros.wind.profiles import Profile, profile_from_dict

#: Directory of the shipped experiment files.
EXPERIMENTS_DIR = Path(__file__).resolve().parent
SUFFIXES = (".yaml", ".yml")
#: Allowed keys at each level of an experiment file.
TOP_KEYS = ("description", "model", "wind", "analysis", "recording")
MODEL_KEYS = ("preset", "variant", "tuning", "overrides")
WIND_KEYS = ("profile", "initial")
RECORDING_KEYS = ("storage", "compression")
TUNINGS = ("none", "optimum")
STORAGES = ("mcap", "sqlite3")
COMPRESSIONS = ("none", "zstd")
#: Analysis settings that must keep quiet < off < on among themselves.
_ORDERED_SETTINGS = ("amplitude_quiet", "amplitude_off", "amplitude_on")
#: Model fields the 'optimum' tuning sets (an override of them would be silently lost).
_TUNED = ("q", "Q", "beta2")


@dataclass(frozen=True)
class ExperimentSpec:
    """One validated experiment.

    Attributes:
        name: the file stem (``restabilization``).
        description: one or two sentences saying what the experiment shows.
        source: the file it was read from.
        preset: model preset the parameters start from.
        variant: model variant the simulator runs.
        tuning: 'none', or 'optimum' (Q, beta2 from the theory's optimal tuning).
        overrides: model parameters set on top of the preset (as written in the file).
        params: the resolved model parameters (preset, overrides, tuning).
        profile: the wind profile; its ``kick`` is the seed perturbation.
        initial: (psi, psi', w, w') set at the start (e.g. on a galloping branch), or None.
        analysis_overrides: analysis settings changed from their defaults.
        analysis: the resolved analysis settings.
        storage: bag storage, 'mcap' or 'sqlite3'.
        compression: 'zstd' or '' (none).
    """

    name: str
    description: str
    source: Path
    preset: str
    variant: str
    tuning: str
    overrides: Mapping[str, Any]
    params: ModelParameters
    profile: Profile
    analysis_overrides: Mapping[str, Any] = field(default_factory=dict)
    analysis: AnalysisSettings = field(default_factory=AnalysisSettings)
    storage: str = "mcap"
    compression: str = "zstd"
    initial: tuple[float, float, float, float] | None = None

    def command(self) -> dict[str, Any]:
        """The wind command that starts this experiment (JSON-ready)."""
        cmd: dict[str, Any] = {"action": "start", "name": self.name,
                               "profile": self.profile.to_dict()}
        if self.initial is not None:
            cmd["initial"] = dict(zip(STATE_KEYS, self.initial, strict=True))
        return cmd

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: declared values and resolved parameters."""
        return {"name": self.name, "description": self.description, "source": str(self.source),
                "preset": self.preset, "variant": self.variant, "tuning": self.tuning,
                "overrides": dict(self.overrides), "params": self.params.to_dict(),
                "profile": self.profile.to_dict(), "profile_summary": self.profile.summary(),
                "initial": (None if self.initial is None
                            else dict(zip(STATE_KEYS, self.initial, strict=True))),
                "analysis": dict(self.analysis_overrides),
                "recording": {"storage": self.storage,
                              "compression": self.compression or "none"}}


def list_experiments() -> tuple[str, ...]:
    """Names of the shipped experiments, sorted."""
    return yaml_stems(EXPERIMENTS_DIR)


def yaml_stems(directory: Path) -> tuple[str, ...]:
    """Stems of the YAML files in ``directory``, sorted (none if it does not exist)."""
    if not directory.is_dir():
        return ()
    return tuple(sorted(p.stem for p in directory.iterdir()
                        if p.suffix in SUFFIXES and p.is_file()))


def experiment_path(name_or_path: str | Path) -> Path:
    """The file of a shipped experiment name, or ``name_or_path`` itself if it is a file.

    Raises:
        ExperimentError: neither a shipped name nor an existing file.
    """
    return named_file(name_or_path, EXPERIMENTS_DIR, kind="experiment",
                      shipped=list_experiments, error=ExperimentError)


def named_file(name_or_path: str | Path, directory: Path, *, kind: str,
               shipped: Callable[[], tuple[str, ...]], error: type[SeesawError]) -> Path:
    """A shipped ``kind`` file of ``directory`` by name, or ``name_or_path`` itself if it is
    a file (a path: it has a YAML suffix or a '/', or exists).

    Raises:
        error: neither a shipped name nor an existing file.
    """
    text = str(name_or_path)
    path = Path(text)
    looks_like_path = path.suffix in SUFFIXES or "/" in text or path.exists()
    if looks_like_path:
        if not path.is_file():
            what = "is not a regular file" if path.exists() else "does not exist"
            msg = f"{kind} file {text!r} {what}; give the path of a .yaml file"
            raise error(msg)
        return path
    for suffix in SUFFIXES:
        candidate = directory / f"{text}{suffix}"
        if candidate.is_file():
            return candidate
    msg = (f"unknown {kind} {text!r} (shipped: {', '.join(shipped()) or 'none'}; "
           "or give a path to a .yaml file)")
    raise error(msg)


def load_experiment(name_or_path: str | Path) -> ExperimentSpec:
    """Read and validate a shipped experiment (by name) or a user's YAML file.

    Raises:
        ExperimentError: the file is missing, not YAML, or a key is unknown, missing or
            invalid; the message names the file and the key path.
    """
    path = experiment_path(name_or_path)
    label = path.name
    text = read_text_file(path, what=f"{label}: experiment file", error=ExperimentError)
    data = _parse_yaml(label, text)
    return spec_from_dict(data, name=path.stem, source=path)


def spec_from_dict(data: Any, *, name: str, source: Path) -> ExperimentSpec:
    """Validated spec from the mapping an experiment file holds.

    Raises:
        ExperimentError: naming ``source``'s file name and the key path.
    """
    label = source.name
    top = _mapping(label, "", data, TOP_KEYS)
    for key in ("description", "model", "wind"):
        if key not in top:
            raise ExperimentError(f"{label}: {key} is required")
    description = top["description"]
    if not isinstance(description, str) or not description.strip():
        msg = f"{label}: description must be a non-empty string, got {description!r}"
        raise ExperimentError(msg)
    preset_name, variant, tuning, overrides, params = _model(label, top["model"])
    profile, initial = _profile(label, top["wind"])
    analysis_overrides, analysis = _analysis(label, top.get("analysis", {}))
    storage, compression = _recording(label, top.get("recording", {}))
    return ExperimentSpec(
        name=name, description=" ".join(description.split()), source=source,
        preset=preset_name, variant=variant, tuning=tuning,
        overrides=MappingProxyType(overrides), params=params, profile=profile,
        analysis_overrides=MappingProxyType(analysis_overrides), analysis=analysis,
        storage=storage, compression=compression, initial=initial)


# --- the parts -------------------------------------------------------------------------

def _parse_yaml(label: str, text: str) -> Any:
    import yaml

    class _UniqueKeyLoader(yaml.SafeLoader):
        pass

    def mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = loader.construct_object(key_node)
            if key in seen:
                line = key_node.start_mark.line + 1
                msg = f"{label}: line {line}: key {key!r} appears twice"
                raise ExperimentError(msg)
            seen.add(key)
        return loader.construct_mapping(node)

    _UniqueKeyLoader.add_constructor(
        yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        msg = f"{label}: not valid YAML{where}: {problem}"
        raise ExperimentError(msg) from None


def _mapping(label: str, where: str, value: Any, allowed: tuple[str, ...] | None
             ) -> dict[str, Any]:
    """``value`` as a dict with string keys, each in ``allowed`` (None: any)."""
    name = where or "the file"
    if value is None:
        value = {}
    if not isinstance(value, Mapping):
        msg = f"{label}: {name} must be a mapping, got {_show(value)}"
        raise ExperimentError(msg)
    for key in value:
        path = f"{where}.{key}" if where else str(key)
        if not isinstance(key, str):
            msg = f"{label}: {path}: keys must be strings, got {key!r}"
            raise ExperimentError(msg)
        if allowed is not None and key not in allowed:
            msg = f"{label}: {path} is not a known key (allowed: {', '.join(allowed)})"
            raise ExperimentError(msg)
    return dict(value)


def _choice(label: str, where: str, value: Any, allowed: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in allowed:
        msg = f"{label}: {where} must be one of {', '.join(allowed)}, got {_show(value)}"
        raise ExperimentError(msg)
    return value


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:57]}..."


def _model(label: str, value: Any
           ) -> tuple[str, str, str, dict[str, Any], ModelParameters]:
    m = _mapping(label, "model", value, MODEL_KEYS)
    preset_name = _choice(label, "model.preset", m.get("preset", "paper"), tuple(PRESETS))
    variant = _choice(label, "model.variant", m.get("variant", "full"), VARIANTS)
    tuning = _choice(label, "model.tuning", m.get("tuning", "none"), TUNINGS)
    overrides = _mapping(label, "model.overrides", m.get("overrides", {}), None)
    base = PRESETS[preset_name]
    for key, v in overrides.items():
        where = f"model.overrides.{key}"
        if tuning == "optimum" and key in _TUNED:
            msg = (f"{label}: {where} conflicts with model.tuning = optimum, which sets Q "
                   "and beta2 (remove one of them)")
            raise ExperimentError(msg)
        if isinstance(v, bool) or (key not in ("cn",) and not isinstance(v, (int, float))):
            msg = f"{label}: {where} must be a number, got {_show(v)}"
            raise ExperimentError(msg)
        try:
            from_mapping({key: v}, base=base)
        except ParameterError as exc:
            msg = f"{label}: {where}: {exc}"
            raise ExperimentError(msg) from None
    try:
        params = from_mapping(overrides, base=base)
    except ParameterError as exc:
        msg = f"{label}: model.overrides: {exc}"
        raise ExperimentError(msg) from None
    if tuning == "optimum":
        params = _optimum(label, params, variant)
    return preset_name, variant, tuning, overrides, params


def _optimum(label: str, p: ModelParameters, variant: str) -> ModelParameters:
    from seesaw_ros.theory.optimum import optimal_tuning

    if variant != "full":
        msg = (f"{label}: model.tuning = optimum needs model.variant = full (the optimum "
               f"is computed for the full model), got {variant!r}")
        raise ExperimentError(msg)
    try:
        best = optimal_tuning(p)
    except TheoryError as exc:
        msg = f"{label}: model.tuning = optimum: {exc}"
        raise ExperimentError(msg) from None
    return dataclasses.replace(p, q=best.q, beta2=best.beta2)


def _profile(label: str, value: Any
             ) -> tuple[Profile, tuple[float, float, float, float] | None]:
    w = _mapping(label, "wind", value, WIND_KEYS)
    initial = None
    if "initial" in w:
        try:
            initial = parse_initial(w["initial"], where="wind.initial")
        except WindSpecError as exc:
            raise ExperimentError(f"{label}: {exc}") from None
    if "profile" not in w:
        raise ExperimentError(f"{label}: wind.profile is required")
    try:
        profile = profile_from_dict(w["profile"], where="wind.profile")
    except WindSpecError as exc:
        raise ExperimentError(f"{label}: {exc}") from None
    if not math.isfinite(profile.duration):
        msg = (f"{label}: wind.profile has type {profile.kind!r}, which never ends; an "
               "experiment needs a finite profile (staircase, sweep, ramp or csv)")
        raise ExperimentError(msg)
    if profile.kick == 0.0 and profile.turbulence is None:
        msg = (f"{label}: wind.profile.kick must be non-zero: a state of exactly zero never "
               "gallops, so each plateau needs a seed kick, or give wind.profile.turbulence "
               "(seeded gusts perturb it)")
        raise ExperimentError(msg)
    return profile, initial


def _analysis(label: str, value: Any) -> tuple[dict[str, Any], AnalysisSettings]:
    defaults = AnalysisSettings().to_dict()
    a = _mapping(label, "analysis", value, tuple(defaults))
    norm: dict[str, Any] = {}
    for key, v in a.items():
        where = f"analysis.{key}"
        want = type(defaults[key])
        ok = not isinstance(v, bool) and (
            isinstance(v, int) if want is int else isinstance(v, (int, float)))
        if not ok:
            kind = "an integer" if want is int else "a number"
            msg = f"{label}: {where} must be {kind}, got {_show(v)}"
            raise ExperimentError(msg)
        norm[key] = want(v)
    # The amplitude thresholds are ordered against each other: a valid amplitude_off /
    # amplitude_on pair is checked together, not each against the other's default.
    ordered = {k: norm[k] for k in _ORDERED_SETTINGS if k in norm}
    alone = [({key: v}, f"analysis.{key}") for key, v in norm.items() if key not in ordered]
    if ordered:
        alone.append((ordered, f"analysis.{next(iter(ordered))}" if len(ordered) == 1
                      else "analysis"))
    for values, where in alone:
        try:
            AnalysisSettings.from_dict(values)
        except AnalysisError as exc:
            msg = f"{label}: {where}: {exc}"
            raise ExperimentError(msg) from None
    try:
        settings = AnalysisSettings.from_dict(norm)
    except AnalysisError as exc:
        msg = f"{label}: analysis: {exc}"
        raise ExperimentError(msg) from None
    return norm, settings


def _recording(label: str, value: Any) -> tuple[str, str]:
    r = _mapping(label, "recording", value, RECORDING_KEYS)
    storage = _choice(label, "recording.storage", r.get("storage", "mcap"), STORAGES)
    compression = _choice(label, "recording.compression", r.get("compression", "zstd"),
                          COMPRESSIONS)
    return storage, "" if compression == "none" else compression
