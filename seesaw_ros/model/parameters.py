"""Dimensionless model parameters of equations (2.19)-(2.20), presets and parameter files."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

from seesaw_ros.errors import ParameterError, ParameterFileError, close_matches
from seesaw_ros.textfile import read_text_file

#: Accepted spellings of a parameter name, mapped to the field that holds it: the paper's
#: symbols (Q, the Greek letters, c~3) and their spelled-out forms.
ALIASES = {
    "epsilon": "eps", "ε": "eps",
    "Q": "q",
    "β1": "beta1", "β2": "beta2",
    **{f"η{i}": f"eta{i}" for i in range(1, 8)},
    "c3_tilde": "c3", "ct3": "c3", "c̃3": "c3",
}
SCALAR_KEYS = (
    "eps", "beta1", "beta2", "q",
    "eta1", "eta2", "eta3", "eta4", "eta5", "eta6", "eta7",
    "u_min",
)


class Bound(NamedTuple):
    """The allowed interval of a scalar parameter and the text an error shows for it."""

    low: float | None
    high: float | None
    low_open: bool
    high_open: bool
    allowed: str

    def contains(self, x: float) -> bool:
        """True if ``x`` lies in the interval."""
        above = self.low is None or x > self.low or (x == self.low and not self.low_open)
        below = self.high is None or x < self.high or (x == self.high and not self.high_open)
        return above and below


_ETA = "{} >= 0 (it is a ratio of masses, lengths and stiffnesses)"
#: The range of every scalar field; :class:`ModelParameters` and the ROS parameter
#: descriptors of the simulator both take them from here.
BOUNDS: dict[str, Bound] = {
    "eps": Bound(0.0, 1.0, True, True, "0 < eps < 1"),
    "beta1": Bound(0.0, None, True, False,
                   "beta1 > 0; U is defined relative to the structural damping"),
    "beta2": Bound(0.0, None, False, False, "beta2 >= 0"),
    "q": Bound(0.0, None, True, False, "Q > 0"),
    **{f"eta{i}": Bound(0.0, None, False, False, _ETA.format(f"eta{i}")) for i in range(1, 8)},
    "u_min": Bound(0.0, 1.0, True, True, "0 < u_min < 1 (below the no-absorber onset U = 1)"),
}
KEYS = (*SCALAR_KEYS, "cn", "c1", "c3")


def _finite(name: str, value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        msg = f"parameter {name!r} must be a number, got {value!r}"
        raise ParameterError(msg) from None
    if not math.isfinite(x):
        msg = f"parameter {name!r} must be finite, got {x!r}"
        raise ParameterError(msg)
    return x


def parse_cn(value: Any) -> tuple[float, ...]:
    """Odd C_N coefficients (c1, c3, c5, ...) from a list of them or a {power: coefficient} map.

    A map may name any odd power; a non-zero even power is an error, because a
    symmetric cross-section has an odd C_N(alpha).
    """
    if isinstance(value, str):
        value = [v for v in value.replace("[", "").replace("]", "").split(",") if v.strip()]
    if isinstance(value, Mapping):
        coeffs: dict[int, float] = {}
        for key, coef in value.items():
            try:
                power = int(str(key).lstrip("c"))
            except ValueError:
                msg = f"parameter 'cn': key {key!r} is not a power of alpha (use 1, 3, 5, ...)"
                raise ParameterError(msg) from None
            c = _finite(f"cn[{power}]", coef)
            if power < 1:
                msg = f"parameter 'cn': power {power} is not allowed (allowed: odd powers >= 1)"
                raise ParameterError(msg)
            if power % 2 == 0:
                if c != 0.0:
                    msg = (
                        f"parameter 'cn': even term alpha^{power} has coefficient {c!r}; C_N"
                        " must be odd (symmetric cross-section), allowed powers are 1, 3, 5, ..."
                    )
                    raise ParameterError(msg)
                continue
            coeffs[power] = c
        top = max(coeffs, default=1)
        return tuple(coeffs.get(p, 0.0) for p in range(1, top + 1, 2))
    try:
        items = list(value)
    except TypeError:
        msg = f"parameter 'cn' must be a list of odd coefficients or a power map, got {value!r}"
        raise ParameterError(msg) from None
    return tuple(_finite(f"cn[{2 * i + 1}]", c) for i, c in enumerate(items))


@dataclass(frozen=True)
class ModelParameters:
    """Dimensionless parameters of the seesaw oscillator with absorber, eqs. (2.19)-(2.20).

    Attributes:
        eps: small parameter epsilon = rho d l R1^3 / (2 a0), in (0, 1).
        beta1: structural damping of the seesaw, eps*beta1 = b1/(a0 Omega1); > 0.
        beta2: absorber damping, beta2 = b2/(m Omega1); >= 0.
        q: absorber tuning Q = Omega2/Omega1; > 0.
        eta1..eta7: inertia and gravity coupling groups (definitions below (2.20)); >= 0.
        cn: odd coefficients (c1, c~3, c~5, ...) of the scaled C_N(alpha); c1 < 0
            (a galloping-prone section), c~k = c_k (d/R)^(k-1).
        u_min: quasi-steady validity floor. For wind U < u_min the aerodynamic load is
            zero (wind off): the term (c1/(beta1 U)) psi'^3 is singular at U -> 0 and
            quasi-steady theory does not hold there. In (0, 1).
    """

    eps: float = 1.33e-3
    beta1: float = 1.285
    beta2: float = 0.028
    q: float = 1.0
    eta1: float = 0.024
    eta2: float = 0.0
    eta3: float = 0.33
    eta4: float = 0.0
    eta5: float = 0.0
    eta6: float = 0.0
    eta7: float = 0.024 / 0.33
    cn: tuple[float, ...] = field(default=(-3.0, 5.867))
    u_min: float = 0.05

    def __post_init__(self) -> None:
        for name in SCALAR_KEYS:
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        object.__setattr__(self, "cn", parse_cn(self.cn))
        _check_ranges(self)

    @property
    def c1(self) -> float:
        """Linear slope of C_N(alpha)."""
        return self.cn[0]

    @property
    def c3(self) -> float:
        """Scaled cubic coefficient c~3 of C_N (0 if absent)."""
        return self.cn[1] if len(self.cn) > 1 else 0.0

    def replace(self, **changes: Any) -> ModelParameters:
        """Return a copy with ``changes`` applied (names as in :data:`KEYS` or aliases)."""
        return from_mapping({**self.to_dict(), **changes})

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready mapping that :func:`from_mapping` turns back into this record."""
        d = dataclasses.asdict(self)
        d["cn"] = list(self.cn)
        return d


def _check_ranges(p: ModelParameters) -> None:
    def bad(name: str, value: object, allowed: str) -> None:
        msg = f"parameter {name!r} = {value!r} is out of range (allowed: {allowed})"
        raise ParameterError(msg)

    for name, bound in BOUNDS.items():
        v = getattr(p, name)
        if not bound.contains(v):
            bad(name, v, bound.allowed)
    if p.eps * p.eta3 >= 1.0:
        bad("eta3", p.eta3, f"eps*eta3 < 1 so that the inertia matrix is positive definite "
            f"(eps = {p.eps!r})")
    if not p.cn:
        bad("cn", p.cn, "at least the linear coefficient c1")
    if p.c1 >= 0.0:
        bad("c1", p.c1, "c1 < 0 (a galloping-prone section; U = -c1 mu / beta1)")


def alias_text() -> str:
    """The aliases grouped by field: ``epsilon/ε=eps, Q=q, ...``."""
    groups: dict[str, list[str]] = {}
    for alias, key in ALIASES.items():
        groups.setdefault(key, []).append(alias)
    return ", ".join(f"{'/'.join(names)}={key}" for key, names in groups.items())


def canonical_name(name: str) -> str:
    """The field name (as in :data:`KEYS`) of ``name`` or of its alias (``Q`` -> ``q``).

    Raises:
        ParameterError: ``name`` is neither a parameter nor an alias, naming both lists.
    """
    key = ALIASES.get(name, name)
    if key not in KEYS:
        msg = (f"unknown parameter {name!r}{close_matches(name, (*KEYS, *ALIASES))} (known: "
               f"{', '.join(KEYS)}; aliases: {alias_text()})")
        raise ParameterError(msg)
    return key


def from_mapping(values: Mapping[str, Any], *, base: ModelParameters | None = None
                 ) -> ModelParameters:
    """Build parameters from a mapping of names to values, on top of ``base``.

    Raises:
        ParameterError: on an unknown key or an invalid value.
    """
    current = (base or ModelParameters()).to_dict()
    cn = list(current.pop("cn"))
    for raw_key, value in values.items():
        key = canonical_name(raw_key)
        if key == "cn":
            cn = list(parse_cn(value))
        elif key in ("c1", "c3"):
            i = 0 if key == "c1" else 1
            cn += [0.0] * (i + 1 - len(cn))
            cn[i] = _finite(key, value)
        else:
            current[key] = value
    return ModelParameters(**current, cn=tuple(cn))


PRESETS: dict[str, ModelParameters] = {
    # The paper's section 3 values. The paper gives no eta2, eta4, eta5 or eta6: they are
    # 0 here (absorber at the cylinder centre, gravity couplings neglected), and
    # eta7 = d^2/R^2 = eta1/eta3 follows from the definitions below (2.20).
    "paper": ModelParameters(),
    # Figure 3(b): the re-stabilizing optimum damping case of section 3.1.
    "paper-q1022": ModelParameters(q=1.022),
}
# What the paper leaves open (eta2, eta4-eta7): docs/model.md, "Parameters".
PRESETS_DOC = {
    "paper": "paper section 3 values at Q = 1 (Figure 5); eta2 = eta4 = eta5 = eta6 = 0 "
             "(not given by the paper), eta7 = eta1/eta3",
    "paper-q1022": "as 'paper' with Q = 1.022 (Figure 3(b), three stability boundaries)",
}


def preset(name: str) -> ModelParameters:
    """The named parameter preset.

    ``paper`` holds the paper's section 3 values (eps = 1.33e-3, eta1 = 0.024, eta3 = 0.33,
    beta1 = 1.285, c1 = -3, c~3 = 5.867, beta2 = 0.028, Q = 1). The paper gives no values for
    eta2, eta4, eta5 or eta6; the preset sets them to 0. eta7 = d^2/R^2 = eta1/eta3 follows
    from the definitions below (2.20). ``paper-q1022`` is the same with Q = 1.022.
    """
    try:
        return PRESETS[name]
    except KeyError:
        msg = f"unknown preset {name!r} (known: {', '.join(PRESETS)})"
        raise ParameterError(msg) from None


def read_mapping_file(path: str | Path) -> dict[str, Any]:
    """Read a YAML or JSON file holding one mapping."""
    p = Path(path)
    text = read_text_file(p, what="parameter file", error=ParameterFileError)
    try:
        if p.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            import yaml

            data = yaml.safe_load(text)
    except Exception as exc:  # noqa: BLE001 - any parser error means a malformed file
        msg = f"parameter file {str(p)!r} is not valid {p.suffix.lstrip('.') or 'YAML'}: {exc}"
        raise ParameterFileError(msg) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        msg = f"parameter file {str(p)!r} must hold a mapping of names to values"
        raise ParameterFileError(msg)
    return data


def load_parameters(path: str | Path, *, base: ModelParameters | None = None
                    ) -> ModelParameters:
    """Load parameters from a YAML or JSON file; a ``preset`` key selects the base.

    Raises:
        ParameterFileError: if the file is unreadable, malformed or has unknown keys.
    """
    data = read_mapping_file(path)
    name = data.pop("preset", None)
    if name is not None:
        base = preset(str(name))
    try:
        return from_mapping(data, base=base)
    except ParameterFileError:
        raise
    except ParameterError as exc:
        msg = f"parameter file {str(path)!r}: {exc}"
        raise ParameterFileError(msg) from None


def parse_override(text: str) -> tuple[str, str]:
    """Split a ``KEY=VALUE`` (or ROS-style ``KEY:=VALUE``) override into its two strings.

    A comma list or JSON list stays a string for ``cn``.
    """
    key, sep, value = text.partition(":=") if ":=" in text else text.partition("=")
    key = key.strip()
    if not sep or not key:
        msg = f"override {text!r} must look like KEY=VALUE, e.g. Q=1.022"
        raise ParameterError(msg)
    return key, value.strip()


def parse_overrides(overrides: list[str] | tuple[str, ...]) -> dict[str, str]:
    """``KEY=VALUE`` overrides as a mapping; a name given twice (or by two aliases) fails."""
    out: dict[str, str] = {}
    seen: dict[str, str] = {}
    for text in overrides:
        key, value = parse_override(text)
        field_name = ALIASES.get(key, key)
        if field_name in seen:
            msg = (f"override {text!r}: {field_name!r} is already set by "
                   f"{seen[field_name]!r}; give each parameter once")
            raise ParameterError(msg)
        seen[field_name] = text
        out[key] = value
    return out


def resolve(*, preset_name: str | None = None, params_file: str | Path | None = None,
            overrides: list[str] | tuple[str, ...] = ()) -> ModelParameters:
    """Parameters from a preset, then a file on top, then ``KEY=VALUE`` overrides."""
    base = preset(preset_name) if preset_name else ModelParameters()
    if params_file:
        base = load_parameters(params_file, base=base)
    return from_mapping(parse_overrides(overrides), base=base)
