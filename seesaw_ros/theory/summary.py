"""One JSON-ready record of what the theory predicts for a parameter set, and its text form."""

from __future__ import annotations

import math
from typing import Any

from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.asymptotic import critical_u
from seesaw_ros.theory.harmonic_balance import harmonic_balance_boundaries
from seesaw_ros.theory.linear import check_variant, stability_boundaries, stability_intervals
from seesaw_ros.theory.optimum import optimal_tuning


def _interval(a: float, b: float) -> list[float | None]:
    return [a, None if math.isinf(b) else b]


def theory_summary(p: ModelParameters, *, u_max: float = 12.0, variant: str = "full",
                   optimum: bool = False) -> dict[str, Any]:
    """Linear, harmonic-balance and asymptotic predictions up to ``u_max``, as plain data.

    Infinity (the open end of a final unstable interval) is written as ``None``, so the
    result is valid JSON. With ``optimum=True`` the optimal tuning over the default box
    of :func:`~seesaw_ros.theory.optimum.optimal_tuning` is added (the other
    parameters of ``p`` are kept).

    Raises:
        TheoryError: on an unknown variant or an invalid ``u_max``.
    """
    has_absorber = check_variant(variant)
    bounds = stability_boundaries(p, u_max=u_max, variant=variant)
    inter = stability_intervals(p, u_max=u_max, variant=variant)
    hb = harmonic_balance_boundaries(p, u_max=u_max, variant=variant)
    out: dict[str, Any] = {
        "variant": variant,
        "u_max": float(u_max),
        "linear": {
            "boundaries": [b.u for b in bounds],
            "omega": [b.omega for b in bounds],
            "omega_sq": [b.omega_sq for b in bounds],
            "directions": [b.direction for b in bounds],
            "unstable_intervals": [_interval(a, b) for a, b in inter.unstable],
            "stable_intervals": [_interval(a, b) for a, b in inter.stable],
        },
        "harmonic_balance": {
            "boundaries": [b.u for b in hb],
            "omega": [b.omega for b in hb],
            "omega_sq": [b.omega_sq for b in hb],
            "directions": [b.direction for b in hb],
        },
        "asymptotic": {"critical_u": critical_u(p) if has_absorber else 1.0},
    }
    if optimum:
        o = optimal_tuning(p)
        out["optimum"] = {"u": o.u, "q": o.q, "beta2": o.beta2, "omega": o.omega}
    return out


def _nums(xs: list[float], fmt: str = ".4f") -> str:
    return ", ".join(format(x, fmt) for x in xs) or "none"


def _spans(spans: list[list[float | None]]) -> str:
    return ", ".join(f"({a:.4f}, {'inf' if b is None else format(b, '.4f')})"
                     for a, b in spans) or "none"


def format_summary(d: dict[str, Any]) -> str:
    """Compact human-readable text of a :func:`theory_summary` record."""
    lin, hb = d["linear"], d["harmonic_balance"]
    lines = [
        f"theory ({d.get('variant', 'full')}, U <= {d.get('u_max', float('nan')):g})",
        "  linear boundaries U: " + _nums(lin["boundaries"]),
    ]
    if lin["boundaries"]:
        lines.append("    Omega: " + _nums(lin["omega"]) + "; Omega^2: " + _nums(lin["omega_sq"]))
        lines.append("    " + ", ".join(lin["directions"]))
    lines += [
        "  stable on: " + _spans(lin["stable_intervals"]),
        "  unstable on: " + _spans(lin["unstable_intervals"]),
        "  harmonic balance U: " + _nums(hb["boundaries"]),
        f"  asymptotic critical U: {d['asymptotic']['critical_u']:.4f}",
    ]
    if "optimum" in d:
        o = d["optimum"]
        lines.append(f"  optimum: U = {o['u']:.4f} at Q = {o['q']:.5f}, "
                     f"beta2 = {o['beta2']:.5f}, Omega = {o['omega']:.4f}")
    return "\n".join(lines)
