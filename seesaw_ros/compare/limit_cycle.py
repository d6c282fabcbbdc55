"""What a run measured against the continued branches of limit cycles.

The branches (:func:`seesaw_ros.theory.continuation.limit_cycle_branches`) are continued
over the run's winds. Two checks make the ``limit_cycle`` verdict:

1. every saturated plateau amplitude against the stable cycle at the same U (the nearest
   one when several coexist), within ``cycle_amplitude_rel``; a saturated plateau where no
   stable cycle exists disagrees;
2. every measured collapse against the nearest computed fold of cycles: it agrees when
   the fold lies within one level spacing (the collapse's bracket width) of the collapse.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from seesaw_ros.analysis.records import BoundaryEstimate
from seesaw_ros.compare.load import RunData
from seesaw_ros.errors import TheoryError
from seesaw_ros.theory.continuation import BranchSet, limit_cycle_branches

#: Winds beyond the run's range the branches are continued over (a fold just outside
#: the last level still counts).
U_MARGIN = 0.5


class CycleRow(NamedTuple):
    """A saturated plateau against the stable cycle at its wind.

    Attributes:
        u: plateau wind. leg: its leg. amplitude: measured steady amplitude.
        branch: amplitude of the nearest stable cycle at ``u`` (NaN: none there).
        rel_diff: amplitude / branch - 1. agrees: |rel_diff| within tolerance.
    """

    u: float
    leg: str
    amplitude: float
    branch: float
    rel_diff: float
    agrees: bool


class FoldRow(NamedTuple):
    """A measured collapse against the nearest computed fold of cycles.

    Attributes:
        u: the collapse (bracket midpoint). direction: its leg. u_lo, u_hi: the bracket.
        fold_u: nearest fold (NaN: the branches have none). diff: u - fold_u.
        agrees: |diff| <= u_hi - u_lo (one level spacing).
    """

    u: float
    direction: str
    u_lo: float
    u_hi: float
    fold_u: float
    diff: float
    agrees: bool


class CycleComparison(NamedTuple):
    """One run's limit-cycle tables.

    Attributes:
        branches: the continued branches (None when the theory could not give them).
        error: why there are none ('' otherwise).
        amplitudes: saturated plateaus against the stable cycles.
        folds: measured collapses against the computed folds.
    """

    branches: BranchSet | None
    error: str
    amplitudes: tuple[CycleRow, ...]
    folds: tuple[FoldRow, ...]


def run_branches(run: RunData) -> tuple[BranchSet | None, str]:
    """The branches over the run's winds (plus a margin), or None and the reason."""
    us = [pl.u for pl in run.plateaus] or [float(run.rows[:, 5].min()),
                                            float(run.rows[:, 5].max())]
    lo, hi = max(0.0, min(us) - U_MARGIN), max(us) + U_MARGIN
    try:
        return limit_cycle_branches(run.params, variant=run.variant, u_range=(lo, hi)), ""
    except TheoryError as exc:
        return None, str(exc)


def nearest_stable(branches: BranchSet, u: float, amplitude: float) -> float:
    """The stable cycle amplitude at ``u`` nearest ``amplitude``, NaN if there is none."""
    amps = branches.stable_amplitudes_at(u)
    return min(amps, key=lambda a: abs(a - amplitude)) if amps else math.nan


def compare_cycles(run: RunData, boundaries: Sequence[BoundaryEstimate], *,
                   rel_tol: float) -> CycleComparison:
    """Saturated amplitudes and collapses of ``run`` against its branches."""
    branches, error = run_branches(run)
    if branches is None:
        return CycleComparison(None, error, (), ())
    rows = []
    for pl in run.plateaus:
        if pl.regime != "saturated" or not math.isfinite(pl.amplitude):
            continue
        a = nearest_stable(branches, pl.u, pl.amplitude)
        rel = pl.amplitude / a - 1.0 if math.isfinite(a) and a > 0 else math.nan
        rows.append(CycleRow(pl.u, pl.leg, pl.amplitude, a, rel,
                             math.isfinite(rel) and abs(rel) <= rel_tol))
    folds = [f.u for f in branches.folds()]
    fold_rows = []
    for b in boundaries:
        if b.kind != "collapse":
            continue
        f = min(folds, key=lambda x: abs(x - b.u)) if folds else math.nan
        fold_rows.append(FoldRow(b.u, b.direction, b.u_lo, b.u_hi, f, b.u - f,
                                 math.isfinite(f) and abs(b.u - f) <= b.u_hi - b.u_lo))
    return CycleComparison(branches, "", tuple(rows), tuple(fold_rows))


def cycle_verdict_parts(cc: CycleComparison, rel_tol: float
                        ) -> tuple[list[str], list[str], int]:
    """(failures, agreements, checks) of the ``limit_cycle`` verdict."""
    if cc.branches is None:
        return [], [f"no branches: {cc.error}"], 0
    fails, parts = [], []
    bad = [r for r in cc.amplitudes if not r.agrees]
    none = [r for r in bad if not math.isfinite(r.branch)]
    off = [r for r in bad if math.isfinite(r.branch)]
    if none:
        fails.append("the simulation saturates at U=" + ", ".join(f"{r.u:g} ({r.leg})"
                                                                 for r in none)
                     + " where the branches have no stable cycle")
    if off:
        w = max(off, key=lambda r: abs(r.rel_diff))
        fails.append(f"{len(off)} of {len(cc.amplitudes)} saturated amplitudes differ from "
                     f"the stable cycle by more than {100 * rel_tol:g} %; worst at U={w.u:g} "
                     f"({w.leg}): measured {w.amplitude:.5f}, branch {w.branch:.5f} "
                     f"({100 * w.rel_diff:+.2f} %)")
    if cc.amplitudes and not bad:
        w = max(cc.amplitudes, key=lambda r: abs(r.rel_diff))
        parts.append(f"{len(cc.amplitudes)} saturated amplitudes within {100 * rel_tol:g} % "
                     f"of the stable cycle (largest {100 * abs(w.rel_diff):.2f} % at "
                     f"U={w.u:g}, {w.leg})")
    for r in cc.folds:
        where = f"collapse on the {r.direction} leg in [{r.u_lo:g}, {r.u_hi:g}]"
        if r.agrees:
            parts.append(f"{where} at the fold U={r.fold_u:.4f}")
        elif math.isfinite(r.fold_u):
            fails.append(f"{where}; the nearest fold of cycles is at U={r.fold_u:.4f}, more "
                         "than one level spacing away")
        else:
            fails.append(f"{where}, but the branches have no fold of cycles")
    return fails, parts, len(cc.amplitudes) + len(cc.folds)
