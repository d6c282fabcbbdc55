"""What a recorded run measured against what the linear and asymptotic theories predict.

Three tables per run:

1. amplitudes of the galloping plateaus against the slow-flow amplitude A(U) of (3.43)
   (A0 of (3.44) without absorber) and against A0; only 'saturated' plateaus (a limit
   cycle reached) are compared, a 'nonlinear' one is still moving;
2. growth rates of the plateaus with a linear rate ('linear' ones, and 'saturated' ones
   that grew from their kick) against max Re(lambda) of the linearization and against
   the slow-flow rate -(eps/2) a(U) of (3.42);
3. located stability boundaries against the nearest linear boundary of the same kind and
   against the asymptotic critical wind (which predicts one onset and no
   re-stabilization).

A fourth check, the ``limit_cycle`` verdict, puts the saturated amplitudes and measured
collapses against the continued branches of limit cycles (:mod:`.limit_cycle`).

A boundary located by 'plateau_sigma_interp' is where the straight line through the two
plateaus' rates crosses zero. Over a wide bracket that chord misses the true zero of a
curved sigma(U) (a 5.5..6.5 bracket at Q = 1.022 puts it 0.16 below the linear
boundary), so it is compared with the same chord of the theory's rate over the same
bracket: it agrees when within ``boundary_u`` of that chord's zero (of the boundary
itself when the theory's rate does not change sign in the bracket). One located by
'amplitude_collapse' is only bracketed (galloping was lost somewhere between two
plateaus, possibly late: the cycle decays slowly), so it agrees when the theory's
boundary lies in its bracket widened by ``boundary_u``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import NamedTuple

import numpy as np

from seesaw_ros.analysis.boundary import CYCLE_KINDS, kind_along_u
from seesaw_ros.compare.limit_cycle import CycleComparison, compare_cycles, cycle_verdict_parts
from seesaw_ros.compare.load import RunData
from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory import asymptotic
from seesaw_ros.theory.linear import (
    DESTABILIZING, RESTABILIZING, Boundary, check_variant, growth_rates, stability_boundaries,
)

THEORIES = ("linear", "asymptotic", "limit_cycle")
AGREES, DISAGREES, UNTESTED = "agrees", "disagrees", "untested"
_KIND_DIRECTION = {"onset": DESTABILIZING, "restabilization": RESTABILIZING}


@dataclass(frozen=True)
class Tolerances:
    """When a measurement counts as agreeing with a prediction.

    Attributes:
        boundary_u: largest |U_measured - U_theory| of a boundary.
        sigma_rel: relative tolerance of a growth rate ...
        sigma_abs: ... or this absolute one in 1/tau, whichever is larger (rates near a
            boundary are near 0, where a relative tolerance means nothing).
        amplitude_rel: relative tolerance of a saturated amplitude.
        cycle_amplitude_rel: relative tolerance of a saturated amplitude against the
            continued stable cycle (a settled plateau is within about 0.5 % of it).
    """

    boundary_u: float = 0.1
    sigma_rel: float = 0.10
    sigma_abs: float = 1e-5
    amplitude_rel: float = 0.02
    cycle_amplitude_rel: float = 0.01

    def __post_init__(self) -> None:
        for name, v in asdict(self).items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 \
                    or not math.isfinite(v):
                msg = f"tolerance {name!r} = {v!r} must be a finite number > 0"
                raise TheoryError(msg)

    def sigma_ok(self, measured: float, theory: float) -> bool:
        """Whether a measured rate agrees with a predicted one."""
        return abs(measured - theory) <= max(self.sigma_rel * abs(theory), self.sigma_abs)

    def describe(self) -> str:
        """The tolerances in words."""
        return (f"boundaries within ±{self.boundary_u:g} in U, growth rates within "
                f"{100 * self.sigma_rel:g} % or {self.sigma_abs:g} /tau, saturated amplitudes "
                f"within {100 * self.amplitude_rel:g} % (slow flow) and "
                f"{100 * self.cycle_amplitude_rel:g} % (continued cycles), collapses within "
                "one level spacing of a fold")


class AmplitudeRow(NamedTuple):
    """A galloping plateau's amplitude against the slow flow.

    Attributes:
        u: plateau wind. leg: 'up', 'down' or 'flat'. regime: the plateau's regime.
        amplitude: measured steady amplitude of psi. amplitude_std: its spread.
        theory: A(U) of (3.43), or A0 without absorber (NaN: the slow flow has no cycle).
        a0: A0(U) of (3.44), the amplitude without absorber.
        rel_diff: amplitude / theory - 1. rel_diff_a0: amplitude / a0 - 1.
        compared: whether the plateau is saturated, hence compared.
        agrees: |rel_diff| <= amplitude_rel (None when not compared).
    """

    u: float
    leg: str
    regime: str
    amplitude: float
    amplitude_std: float
    theory: float
    a0: float
    rel_diff: float
    rel_diff_a0: float
    compared: bool
    agrees: bool | None


class GrowthRow(NamedTuple):
    """A linear plateau's growth rate against both theories (rates in 1/tau).

    Attributes:
        u: plateau wind. leg: its leg. sigma: measured rate. sigma_stderr: its error.
        n_cycles: cycles fitted. linear: max Re(lambda). diff_linear: sigma - linear.
        agrees_linear: within tolerance. slow_flow: -(eps/2) a(U) of (3.42).
        diff_slow_flow: sigma - slow_flow. agrees_slow_flow: within tolerance.
    """

    u: float
    leg: str
    sigma: float
    sigma_stderr: float
    n_cycles: int
    linear: float
    diff_linear: float
    agrees_linear: bool
    slow_flow: float
    diff_slow_flow: float
    agrees_slow_flow: bool


class BoundaryRow(NamedTuple):
    """A located boundary against the theories.

    Attributes:
        u: estimated wind. direction: leg it was found on. kind: 'onset' or
        'restabilization'. method: how it was located. u_lo, u_hi: its bracket.
        u_stderr: standard error (NaN for 'amplitude_collapse').
        linear_u: nearest linear boundary of the same kind (NaN: none of that kind).
        diff_linear: u - linear_u. agrees_linear: see the module docstring.
        asymptotic_u: the asymptotic critical wind for an onset, NaN for a
            re-stabilization (the slow flow has none). diff_asymptotic: u - asymptotic_u.
        agrees_asymptotic: as for linear; False for any re-stabilization.
        linear_chord_u: where the chord of max Re(lambda) over [u_lo, u_hi] crosses zero,
            what a 'plateau_sigma_interp' boundary is compared with (NaN: another
            method, or the rate keeps its sign over the bracket).
        asymptotic_chord_u: the same for the slow-flow rate (3.42).
    """

    u: float
    direction: str
    kind: str
    method: str
    u_lo: float
    u_hi: float
    u_stderr: float
    linear_u: float
    diff_linear: float
    agrees_linear: bool
    asymptotic_u: float
    diff_asymptotic: float
    agrees_asymptotic: bool
    linear_chord_u: float = math.nan
    asymptotic_chord_u: float = math.nan


class Verdict(NamedTuple):
    """Whether one theory agrees with one run (or all runs).

    Attributes:
        theory: 'linear', 'asymptotic' or 'limit_cycle'.
        status: 'agrees', 'disagrees' or 'untested' (nothing to compare).
        summary: one sentence with the numbers.
        details: one line per failed check, then notes.
    """

    theory: str
    status: str
    summary: str
    details: tuple[str, ...]


class TheoryCurves(NamedTuple):
    """Predictions for one run's parameters and variant.

    Attributes:
        boundaries: linear stability boundaries up to ``u_max``.
        critical_u: the asymptotic critical wind (1 without absorber).
        u_max: upper end of the boundary scan.
    """

    boundaries: tuple[Boundary, ...]
    critical_u: float
    u_max: float


class RunComparison(NamedTuple):
    """One run's tables and verdicts."""

    run: RunData
    theory: TheoryCurves
    amplitudes: tuple[AmplitudeRow, ...]
    growth: tuple[GrowthRow, ...]
    boundaries: tuple[BoundaryRow, ...]
    verdicts: dict[str, Verdict]
    cycles: CycleComparison


# --- the predictions -------------------------------------------------------------------

def has_absorber(variant: str) -> bool:
    """Whether the variant has the absorber (TheoryError on an unknown variant)."""
    return check_variant(variant)


def linear_sigma(p: ModelParameters, variant: str, u: float | np.ndarray) -> np.ndarray:
    """max Re(lambda) of the linearization at ``u`` (1/tau)."""
    return np.asarray(growth_rates(p, u, variant=variant).sigma, dtype=float)


def slow_flow_sigma(p: ModelParameters, variant: str, u: float | np.ndarray) -> np.ndarray:
    """Linear rate of the slow flow (3.42), -(eps/2) a(U) (1/tau).

    Without absorber the eta3 term is absent, so it is -(eps/2) beta1 (1 - U).
    """
    if has_absorber(variant):
        return np.asarray(asymptotic.slow_flow_growth_rate(p, u), dtype=float)
    return -0.5 * p.eps * p.beta1 * (1.0 - np.asarray(u, dtype=float))


def asymptotic_amplitude(p: ModelParameters, variant: str, u: float | np.ndarray
                         ) -> np.ndarray:
    """A(U) of (3.43) with absorber, A0(U) of (3.44) without; NaN where none exists."""
    if has_absorber(variant):
        return np.asarray(asymptotic.amplitude(p, u), dtype=float)
    return np.asarray(asymptotic.amplitude_no_absorber(p, u), dtype=float)


def asymptotic_critical_u(p: ModelParameters, variant: str) -> float:
    """Critical wind of the slow flow: after (3.42) with absorber, 1 without."""
    return asymptotic.critical_u(p) if has_absorber(variant) else 1.0


def _wind_range(run: RunData) -> tuple[float, float]:
    us = [pl.u for pl in run.plateaus] or [float(run.rows[:, 5].min()),
                                            float(run.rows[:, 5].max())]
    return min(us), max(us)


def theory_curves(run: RunData) -> TheoryCurves:
    """Linear boundaries (up to 1 above the run's highest wind) and the critical wind."""
    u_max = max(_wind_range(run)[1] + 1.0, 2.0)
    return TheoryCurves(stability_boundaries(run.params, u_max=u_max, variant=run.variant),
                        asymptotic_critical_u(run.params, run.variant), u_max)


# --- the tables ------------------------------------------------------------------------

def _f(x: float | np.ndarray) -> float:
    return float(np.asarray(x))


def _ratio(a: float, b: float) -> float:
    return a / b - 1.0 if math.isfinite(a) and math.isfinite(b) and b > 0 else math.nan


def amplitude_rows(run: RunData, tol: Tolerances) -> tuple[AmplitudeRow, ...]:
    """Saturated and nonlinear plateaus against A(U) and A0(U)."""
    out = []
    for pl in run.plateaus:
        if pl.regime not in ("saturated", "nonlinear") or pl.u <= 0:
            continue
        th = _f(asymptotic_amplitude(run.params, run.variant, pl.u))
        a0 = _f(asymptotic.amplitude_no_absorber(run.params, pl.u))
        rel = _ratio(pl.amplitude, th)
        compared = pl.regime == "saturated" and math.isfinite(pl.amplitude)
        agrees = (math.isfinite(rel) and abs(rel) <= tol.amplitude_rel) if compared else None
        out.append(AmplitudeRow(pl.u, pl.leg, pl.regime, pl.amplitude, pl.amplitude_std, th,
                                a0, rel, _ratio(pl.amplitude, a0), compared, agrees))
    return tuple(out)


def growth_rows(run: RunData, tol: Tolerances) -> tuple[GrowthRow, ...]:
    """Linear-regime plateaus with a measured rate against both theories."""
    out = []
    for pl in run.plateaus:
        if not pl.has_linear_rate or not math.isfinite(pl.growth_rate):
            continue
        lin = _f(linear_sigma(run.params, run.variant, pl.u))
        slow = _f(slow_flow_sigma(run.params, run.variant, pl.u))
        s = pl.growth_rate
        out.append(GrowthRow(pl.u, pl.leg, s, pl.growth_rate_stderr, pl.n_cycles, lin, s - lin,
                             tol.sigma_ok(s, lin), slow, s - slow, tol.sigma_ok(s, slow)))
    return tuple(out)


def chord_zero(sigma: Callable[[np.ndarray], np.ndarray], lo: float, hi: float) -> float:
    """Where the straight line through (lo, sigma(lo)) and (hi, sigma(hi)) crosses zero, as
    'plateau_sigma_interp' locates a boundary; NaN when sigma keeps its sign."""
    s_lo, s_hi = (float(x) for x in np.asarray(sigma(np.array([lo, hi])), dtype=float))
    if not (math.isfinite(s_lo) and math.isfinite(s_hi)) or s_lo * s_hi >= 0.0:
        return math.nan
    return (lo * s_hi - hi * s_lo) / (s_hi - s_lo)


def _bracket_ok(b_u: float, method: str, lo: float, hi: float, th: float,
                tol: Tolerances, chord: float = math.nan) -> bool:
    if not math.isfinite(th):
        return False
    if method == "amplitude_collapse":
        return lo - tol.boundary_u <= th <= hi + tol.boundary_u
    if method == "plateau_sigma_interp" and math.isfinite(chord):
        return abs(b_u - chord) <= tol.boundary_u
    return abs(b_u - th) <= tol.boundary_u


def boundary_rows(run: RunData, theory: TheoryCurves, tol: Tolerances
                  ) -> tuple[BoundaryRow, ...]:
    """Located boundaries against the nearest linear one of the same kind and U_crit."""
    out = []
    for b in run.boundaries:
        # A jump sits at its onset's boundary: the table shows the linear one it crossed.
        u_kind = kind_along_u("onset" if b.kind == "jump" else b.kind, b.direction)
        same = [t.u for t in theory.boundaries if t.direction == _KIND_DIRECTION.get(u_kind)]
        lin = min(same, key=lambda x: abs(x - b.u)) if same else math.nan
        asym = theory.critical_u if u_kind == "onset" else math.nan
        chord_lin = chord_asym = math.nan
        if b.method == "plateau_sigma_interp":
            chord_lin = chord_zero(lambda u: linear_sigma(run.params, run.variant, u),
                                   b.u_lo, b.u_hi)
            chord_asym = chord_zero(lambda u: slow_flow_sigma(run.params, run.variant, u),
                                    b.u_lo, b.u_hi)
        out.append(BoundaryRow(
            b.u, b.direction, b.kind, b.method, b.u_lo, b.u_hi, b.u_stderr, lin, b.u - lin,
            _bracket_ok(b.u, b.method, b.u_lo, b.u_hi, lin, tol, chord_lin), asym,
            b.u - asym, _bracket_ok(b.u, b.method, b.u_lo, b.u_hi, asym, tol, chord_asym),
            chord_lin, chord_asym))
    return tuple(out)


# --- the verdicts ----------------------------------------------------------------------

def _g(x: float, fmt: str = ".4g") -> str:
    return "n/a" if x is None or not math.isfinite(x) else format(x, fmt)


def _where(u: float, leg: str) -> str:
    return f"U={u:g} ({leg})"


def _legs(run: RunData) -> list[tuple[str, float, float]]:
    """(leg, lowest U, highest U) of each run of same-direction plateaus."""
    legs: list[tuple[str, float, float]] = []
    prev = None
    for pl in run.plateaus:
        if pl.leg in ("up", "down"):
            if legs and legs[-1][0] == pl.leg:
                name, lo, hi = legs[-1]
                legs[-1] = (name, min(lo, pl.u), max(hi, pl.u))
            else:
                start = prev if prev is not None else pl.u
                legs.append((pl.leg, min(start, pl.u), max(start, pl.u)))
        prev = pl.u
    return legs


def _unlocated(run: RunData, theory: TheoryCurves, rows: Sequence[BoundaryRow],
               tol: Tolerances) -> list[str]:
    notes = []
    for leg, lo, hi in _legs(run):
        for t in theory.boundaries:
            if not lo < t.u < hi:
                continue
            found = any(r.direction == leg and _bracket_ok(
                r.u, r.method, r.u_lo, r.u_hi, t.u, tol,
                r.linear_chord_u if r.linear_u == t.u else math.nan) for r in rows)
            if not found:
                notes.append(f"note: the linear {t.direction} boundary U={t.u:.4f} lies inside "
                             f"the {leg} leg (U {lo:g}..{hi:g}) but no boundary was located "
                             "there (under a limit cycle the trivial state is not observed)")
    return notes


def _status(failures: Sequence[str], checked: int) -> str:
    if failures:
        return DISAGREES
    return AGREES if checked else UNTESTED


def _boundary_line(r: BoundaryRow, theory_u: float, name: str) -> str:
    loc = (f"U={r.u:.4f}" if r.method == "plateau_sigma_interp"
           else f"U in [{r.u_lo:g}, {r.u_hi:g}] (amplitude collapse)")
    return (f"{r.kind} on the {r.direction} leg at {loc}; {name} "
            f"{'has none of that kind' if not math.isfinite(theory_u) else f'U={theory_u:.4f}'}")


def linear_verdict(run: RunData, theory: TheoryCurves, rows_b: Sequence[BoundaryRow],
                   rows_g: Sequence[GrowthRow], tol: Tolerances) -> Verdict:
    """Linear theory: every located boundary and every linear growth rate.

    A collapse (fold of cycles) or a jump (onto a finite cycle; its onset is judged) is no
    linear boundary; the limit-cycle verdict judges a collapse.
    """
    rows_b = [r for r in rows_b if r.kind not in CYCLE_KINDS]
    fails = [_boundary_line(r, r.linear_u, "linear theory") for r in rows_b
             if not r.agrees_linear]
    fails += [f"growth rate at {_where(r.u, r.leg)}: measured {r.sigma:.4g} /tau, linear "
              f"theory {r.linear:.4g} /tau (difference {r.diff_linear:.2g})"
              for r in rows_g if not r.agrees_linear]
    checked = len(rows_b) + len(rows_g)
    status = _status(fails, checked)
    worst_b = max(rows_b, key=lambda r: abs(r.diff_linear) if r.method == "plateau_sigma_interp"
                  else -1.0, default=None)
    worst_g = max(rows_g, key=lambda r: abs(r.diff_linear), default=None)
    parts = []
    if rows_b:
        ok = sum(r.agrees_linear for r in rows_b)
        s = f"{ok} of {len(rows_b)} located boundaries agree"
        if worst_b is not None and worst_b.method == "plateau_sigma_interp":
            s += (f" (largest |dU| of the interpolated ones {abs(worst_b.diff_linear):.3g} at "
                  f"U={worst_b.u:.4f} vs {worst_b.linear_u:.4f})")
        parts.append(s)
    if rows_g and worst_g is not None:
        ok = sum(r.agrees_linear for r in rows_g)
        parts.append(f"{ok} of {len(rows_g)} linear growth rates agree (largest |dsigma| "
                     f"{abs(worst_g.diff_linear):.2g} /tau at U={worst_g.u:g})")
    lead = {AGREES: "linear theory agrees", DISAGREES: "linear theory disagrees",
            UNTESTED: "linear theory untested (no linear plateau or boundary)"}[status]
    summary = lead + (": " + "; ".join(parts) if parts else "")
    return Verdict("linear", status, summary,
                   tuple(fails) + tuple(_unlocated(run, theory, rows_b, tol)))


def asymptotic_verdict(run: RunData, theory: TheoryCurves, rows_b: Sequence[BoundaryRow],
                       rows_g: Sequence[GrowthRow], rows_a: Sequence[AmplitudeRow],
                       tol: Tolerances) -> Verdict:
    """Slow flow: the onset, no re-stabilization, linear rates and saturated amplitudes."""
    fails: list[str] = []
    parts: list[str] = []
    checked = 0
    uc = theory.critical_u
    lin_first = next((t.u for t in theory.boundaries if t.direction == DESTABILIZING), math.nan)
    rows_b = [r for r in rows_b if r.kind not in CYCLE_KINDS]
    onsets = sorted((r for r in rows_b if kind_along_u(r.kind, r.direction) == "onset"),
                    key=lambda r: (r.method != "plateau_sigma_interp", r.u))
    lo, hi = _wind_range(run)
    if onsets:
        first = min(onsets, key=lambda r: r.u if r.method == "plateau_sigma_interp" else r.u_hi)
        checked += 1
        where = (f"U={first.u:.4f}" if first.method == "plateau_sigma_interp"
                 else f"U in [{first.u_lo:g}, {first.u_hi:g}]")
        text = (f"asymptotic theory predicts onset at U={uc:.4f}; the simulation loses "
                f"stability at {where} (linear theory {_g(lin_first, '.4f')})")
        if first.agrees_asymptotic:
            parts.append(f"onset U={uc:.4f} vs measured {where}")
        else:
            fails.append(text)
    elif lo < uc < hi:
        checked += 1
        fails.append(f"asymptotic theory predicts onset at U={uc:.4f}, inside the run's winds "
                     f"{lo:g}..{hi:g}, but no onset was located")
    restab = [r for r in rows_b if kind_along_u(r.kind, r.direction) == "restabilization"]
    if restab:
        checked += 1
        us = ", ".join(f"{r.u:.4f} ({r.direction})" for r in restab)
        lin_r = [t.u for t in theory.boundaries if t.direction == RESTABILIZING]
        fails.append(f"the simulation re-stabilizes at U={us} (linear theory "
                     f"{', '.join(f'{u:.4f}' for u in lin_r) or 'none'}); the asymptotic "
                     "theory has no re-stabilization")
    if rows_g:
        checked += len(rows_g)
        bad = [r for r in rows_g if not r.agrees_slow_flow]
        worst = max(rows_g, key=lambda r: abs(r.diff_slow_flow))
        if bad:
            fails.append(f"{len(bad)} of {len(rows_g)} linear growth rates differ from the "
                         f"slow-flow rate -(eps/2)a(U) beyond tolerance; worst at "
                         f"{_where(worst.u, worst.leg)}: measured {worst.sigma:.4g} /tau, "
                         f"slow flow {worst.slow_flow:.4g} /tau (linear theory "
                         f"{worst.linear:.4g})")
        else:
            parts.append(f"{len(rows_g)} growth rates within tolerance (largest |dsigma| "
                         f"{abs(worst.diff_slow_flow):.2g} /tau)")
    compared = [r for r in rows_a if r.compared]
    if compared:
        checked += len(compared)
        label = "A(U) (3.43)" if has_absorber(run.variant) else "A0(U) (3.44)"
        bad_amp = [r for r in compared if not r.agrees]
        none = [r for r in bad_amp if not math.isfinite(r.theory)]
        off = [r for r in bad_amp if math.isfinite(r.theory)]
        if none:
            fails.append(f"the simulation saturates at U={', '.join(f'{r.u:g}' for r in none)} "
                         f"where {label} has no limit cycle")
        if off:
            wa = max(off, key=lambda r: abs(r.rel_diff))
            fails.append(f"{len(off)} of {len(compared)} saturated amplitudes differ from "
                         f"{label} by more than {100 * tol.amplitude_rel:g} %; worst at "
                         f"{_where(wa.u, wa.leg)}: measured {wa.amplitude:.4f}, theory "
                         f"{wa.theory:.4f} ({100 * wa.rel_diff:+.1f} %)")
        if not bad_amp:
            wa = max(compared, key=lambda r: abs(r.rel_diff))
            parts.append(f"{len(compared)} saturated amplitudes within "
                         f"{100 * tol.amplitude_rel:g} % of {label} (largest "
                         f"{100 * abs(wa.rel_diff):.2f} % at U={wa.u:g})")
    return _checked_verdict("asymptotic", "asymptotic theory", fails, parts, checked,
                            "nothing in the run's range to compare")


def _checked_verdict(theory: str, name: str, fails: list[str], parts: list[str],
                     checked: int, untested: str) -> Verdict:
    """The verdict of ``checked`` checks with these failures and agreements."""
    status = _status(fails, checked)
    if status == AGREES:
        summary = f"{name} agree{'s' if name.endswith('theory') else ''}: " + "; ".join(parts)
    elif status == DISAGREES:
        summary = f"{name} disagree{'s' if name.endswith('theory') else ''}: " + fails[0]
    else:
        summary = f"{name} untested ({untested})"
    return Verdict(theory, status, summary, tuple(fails) + tuple(f"agrees: {p}" for p in parts))


def limit_cycle_verdict(cc: CycleComparison, tol: Tolerances) -> Verdict:
    """Continued cycles: saturated amplitudes and collapses (see :mod:`.limit_cycle`)."""
    fails, parts, checked = cycle_verdict_parts(cc, tol.cycle_amplitude_rel)
    if not checked:
        why, parts = (parts[0] if parts else "no saturated plateau or collapse"), []
    return _checked_verdict("limit_cycle", "limit cycles", fails, parts, checked,
                            why if not checked else "")


def compare_run(run: RunData, *, tolerances: Tolerances | None = None) -> RunComparison:
    """The tables and the three verdicts for one run.

    Raises:
        TheoryError: the run's variant is unknown or its parameters break the theory.
    """
    tol = tolerances or Tolerances()
    theory = theory_curves(run)
    rows_a = amplitude_rows(run, tol)
    rows_g = growth_rows(run, tol)
    rows_b = boundary_rows(run, theory, tol)
    verdicts = {
        "linear": linear_verdict(run, theory, rows_b, rows_g, tol),
        "asymptotic": asymptotic_verdict(run, theory, rows_b, rows_g, rows_a, tol),
    }
    cycles = compare_cycles(run, run.boundaries, rel_tol=tol.cycle_amplitude_rel)
    verdicts["limit_cycle"] = limit_cycle_verdict(cycles, tol)
    return RunComparison(run, theory, rows_a, rows_g, rows_b, verdicts, cycles)


def overall_verdict(theory: str, comparisons: Sequence[RunComparison]) -> Verdict:
    """One theory's verdict over several runs: disagrees if any run disagrees."""
    vs = [(c.run.name, c.verdicts[theory]) for c in comparisons]
    statuses = {v.status for _, v in vs}
    status = DISAGREES if DISAGREES in statuses else AGREES if AGREES in statuses else UNTESTED
    summary = " | ".join(f"{name}: {v.summary}" for name, v in vs)
    details = tuple(f"{name}: {d}" for name, v in vs for d in v.details)
    return Verdict(theory, status, summary, details)
