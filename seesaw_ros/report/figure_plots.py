"""Plots of the paper's Figures 2(a)-5 and the (Q, U) map, one function per figure.

Each takes the records of :mod:`seesaw_ros.report.figure_data` and returns a
matplotlib figure (headless, see :mod:`seesaw_ros.report.plotting`).
"""


from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from seesaw_ros.report import plotting
from seesaw_ros.report.bifurcation_plots import draw_branches
from seesaw_ros.report.figure_data import (
    PAPER_BOUNDARIES_Q1022,
    PAPER_OMEGA_SQ_Q1022,
    PAPER_OPTIMUM,
    AmplitudeComparison,
    OptimumProjection,
    StabilityDiagram,
    StabilityMaps,
    TuningBranches,
    ratio_header,
)
from seesaw_ros.report.stability_map_plot import draw_stability_map
from seesaw_ros.report.tables import (
    BETA2,
    DIRECTION,
    OMEGA_SQ,
    SIGMA,
    Q,
    Table,
    U,
)
from seesaw_ros.theory.continuation import BranchSet
from seesaw_ros.theory.linear import (
    Boundary,
)


def _beta2_label(b: float) -> str:
    return f"$\\beta_2$ = {b:g}"


def _break_at_jumps(x: np.ndarray, y: np.ndarray, *, jump: float = 0.5
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Insert NaN where y jumps by more than ``jump``, so a drop is not drawn as a line."""
    cut = np.nonzero(np.abs(np.diff(y)) > jump)[0] + 1
    return np.insert(x.astype(float), cut, np.nan), np.insert(y.astype(float), cut, np.nan)


def plot_critical_wind_vs_tuning(data: TuningBranches, *, u_top: float = 16.0):
    """Figure 2(a): U(Q) branches as dots, the first instability as a line per beta2."""
    with plotting.style():
        fig, (ax,) = plotting.figure(height=5.2)
        bcol = data.branches.column(BETA2)
        fcol = data.first.column(BETA2)
        for i, b in enumerate(data.beta2s):
            c = plotting.COLORS[i % len(plotting.COLORS)]
            m = bcol == b
            ax.plot(data.branches.column(Q)[m], data.branches.column(U)[m], ".", ms=2.2,
                    color=c, alpha=0.5)
            f = fcol == b
            ax.plot(*_break_at_jumps(data.first.column(Q)[f],
                                     data.first.column("U_first (dimensionless wind)")[f]),
                    "-", color=c, label=_beta2_label(b))
        ax.plot([], [], ".", color="0.4", ms=5,
                label="every boundary branch, (3.27) at the roots of (3.28)")
        ax.plot([PAPER_OPTIMUM["q"]], [PAPER_OPTIMUM["u"]], "k*", ms=11,
                label="paper's optimum U = 8.375 (Q = 1.021, $\\beta_2$ = 0.028)")
        ax.set_xlabel("absorber tuning Q = $\\Omega_2/\\Omega_1$")
        ax.set_ylabel("critical wind U (1 = onset without absorber)")
        ax.set_ylim(0.0, u_top)
        ax.set_xlim(float(data.first.column(Q).min()), float(data.first.column(Q).max()))
        ax.set_title("Fig. 2(a): critical wind U vs absorber tuning Q (linear analysis)\n"
                     "lines: first instability; dots: every boundary branch\n"
                     "($\\eta_3$ = 0.33, $\\beta_1$ = 1.285, $\\epsilon$ = 1.33e-3, "
                     "$c_1$ = -3)", fontsize=10)
        ax.legend(loc="upper left", ncols=2)
    return fig


def plot_optimum_projection(data: OptimumProjection):
    """Figure 2(b): best first instability against beta2, and the tuning that gives it."""
    with plotting.style():
        fig, (ax, axq) = plotting.figure(2, 1, height=6.0, sharex=True, height_ratios=(2.2, 1))
        b = data.curve.column(BETA2)
        ax.plot(b, data.curve.column("U_first_max (dimensionless wind)"), "-o", ms=3,
                color=plotting.COLORS[0], label="max over Q of the first instability")
        o = data.optimum
        ax.plot([o.beta2], [o.u], "D", color=plotting.COLORS[1], ms=8,
                label=f"optimum here: U = {o.u:.3f} at $\\beta_2$ = {o.beta2:.4f}, "
                      f"Q = {o.q:.4f}, $\\Omega$ = {o.omega:.3f}")
        ax.plot([PAPER_OPTIMUM["beta2"]], [PAPER_OPTIMUM["u"]], "k*", ms=12,
                label="paper: U = 8.375 at $\\beta_2$ = 0.028, Q = 1.021, $\\Omega$ = 1.029 "
                      f"(here: {data.paper_point.u:.3f})")
        ax.set_ylabel("highest first instability U")
        ax.set_title("Fig. 2(b): projection of Fig. 2(a) on the ($\\beta_2$, U) plane")
        ax.legend(loc="lower center")
        axq.plot(b, data.curve.column("Q_best (absorber tuning)"), "-o", ms=3,
                 color=plotting.COLORS[2])
        axq.set_ylabel("best tuning Q")
        axq.set_xlabel("absorber damping $\\beta_2$")
    return fig


def plot_periodic_frequencies(data: Table, *, beta2: float, marks: Sequence[Boundary],
                              q_mark: float):
    """Figure 3(a): Omega^2 of the periodic solutions against Q, the Q = ``q_mark`` roots marked."""
    with plotting.style():
        fig, (ax,) = plotting.figure(height=5.0)
        d = data.column(DIRECTION)
        q, s = data.column(Q), data.column(OMEGA_SQ)
        ax.plot(q[d > 0], s[d > 0], ".", ms=2.0, color=plotting.COLORS[1],
                label="destabilizing crossing (U rising)")
        ax.plot(q[d < 0], s[d < 0], ".", ms=2.0, color=plotting.COLORS[0],
                label="restabilizing crossing (U rising)")
        ax.axvline(q_mark, color="0.3", ls="--", lw=1.0)
        for i, m in enumerate(marks):
            ax.plot([q_mark], [m.omega_sq], "ko", ms=5, mfc="none")
            paper = PAPER_OMEGA_SQ_Q1022[i] if i < len(PAPER_OMEGA_SQ_Q1022) else None
            label = f"$\\Omega_{i + 1}^2$ = {m.omega_sq:.4f}" + (
                f" (paper {paper:g})" if paper is not None else "") + f", U = {m.u:.3f}"
            ax.annotate(label, (q_mark, m.omega_sq),
                        xytext=(8, -10 if i == 0 else -3), textcoords="offset points", fontsize=8)
        ax.set_xlabel("absorber tuning Q")
        ax.set_ylabel("$\\Omega^2$ of the periodic solution (3.28)")
        qs, counts = np.unique(q, return_counts=True)
        three = qs[counts >= 3]
        where = (f"three roots (three boundaries) for {three.min():.4f} <= Q <= "
                 f"{three.max():.4f}" if three.size else "no Q with three roots")
        ax.set_title(f"Fig. 3(a): squared frequency $\\Omega^2$ of the periodic solutions "
                     f"of (3.21)-(3.22), $\\beta_2$ = {beta2:g}\n{where}; "
                     f"circles: Q = {q_mark:g}")
        ax.legend(loc="upper left")
    return fig


def plot_stability_diagram(data: StabilityDiagram):
    """Figure 3(b): max Re(lambda) against U, unstable intervals shaded, U1..U3 marked."""
    u, sig = data.curve.column(U), data.curve.column(SIGMA)
    with plotting.style():
        fig, (ax, axz) = plotting.figure(2, 1, height=6.4, height_ratios=(1, 1.2))
        lo = min((b.u for b in data.boundaries), default=float(u[0])) - 0.6
        hi = max((b.u for b in data.boundaries), default=float(u[-1])) + 0.6
        for a, panel in ((ax, "full"), (axz, "zoom")):
            a.plot(u, sig, color="k", lw=1.4, label="max Re $\\lambda$ of the linearization")
            a.axhline(0.0, color="0.3", lw=0.8)
            for i, (x0, x1) in enumerate(data.intervals.unstable):
                a.axvspan(x0, min(x1, float(u[-1])), color=plotting.COLORS[1], alpha=0.15,
                          label="unstable" if i == 0 else None)
            for i, (x0, x1) in enumerate(data.intervals.stable):
                a.axvspan(x0, x1, color=plotting.COLORS[2], alpha=0.12,
                          label="stable" if i == 0 else None)
            for i, b in enumerate(data.boundaries):
                a.axvline(b.u, color="0.2", ls=":", lw=1.0)
                if panel == "zoom":
                    a.annotate(f"U$_{i + 1}$ = {b.u:.3f}", (b.u, 0.0), xytext=(3, 6),
                               textcoords="offset points", fontsize=8.5)
            a.set_ylabel("max Re $\\lambda$ (per $\\tau$)")
        axz.set_xlim(lo, hi)
        m = (u >= lo) & (u <= hi)
        top = float(np.max(np.abs(sig[m])))
        axz.set_ylim(-0.25 * top, 0.25 * top)
        axz.set_xlabel("wind U")
        ax.set_xlim(float(u[0]), float(u[-1]))
        ax.set_xlabel("wind U")
        ax.legend(loc="upper left")
        paper = ", ".join(f"{x:g}" for x in PAPER_BOUNDARIES_Q1022)
        ax.set_title(f"Fig. 3(b): stability of the trivial solution, "
                     f"($\\beta_2$, Q) = ({data.beta2:g}, {data.q:g})")
        axz.set_title(f"zoom on the boundaries (paper: U$_1$, U$_2$, U$_3$ = {paper})",
                      fontsize=9.5)
    return fig


def plot_amplitude_ratios(data: Table, *, qs: Sequence[float], beta2: float):
    """Figure 4: A/A0 against U, one line per Q."""
    u = data.column(U)
    with plotting.style():
        fig, (ax,) = plotting.figure(height=4.8)
        for i, q in enumerate(qs):
            ax.plot(u, data.column(ratio_header(q)), color=plotting.sequential(i, len(qs)),
                    label=f"Q = {q:g}")
        ax.set_xlabel("wind U")
        ax.set_ylabel("amplitude ratio A/A$_0$, (3.45)")
        ax.set_ylim(0.0, 1.02)
        ax.set_xlim(float(u[0]), float(u[-1]))
        ax.set_title(f"Fig. 4: asymptotic amplitude suppression A/A$_0$, $\\beta_2$ = {beta2:g}"
                     "\n(each curve starts at its asymptotic critical wind)")
        ax.legend(loc="lower right")
    return fig


def amplitude_at(theory: Table, u: float) -> float:
    """(3.43) of a Figure 5 theory table at wind ``u``, interpolated linearly."""
    return float(np.interp(u, theory.column(U),
                           theory.column("A with absorber (3.43) (psi amplitude)")))


def plot_amplitude_comparison(data: AmplitudeComparison, *, q: float, beta2: float,
                              branches: BranchSet | None = None):
    """Figure 5: asymptotic A and A0 against U with the simulated steady amplitudes, and
    the continued limit cycles (stable solid, unstable dashed) when ``branches`` is given."""
    th, sim = data.theory, data.simulation
    u = th.column(U)
    a0 = th.column("A0 without absorber (3.44) (psi amplitude)")
    full = next(o for o in data.onsets if o.variant == "full")
    with plotting.style():
        fig, (ax,) = plotting.figure(height=6.2)
        ax.plot(u, a0, color=plotting.COLORS[0], label="A$_0$ without absorber, asymptotic (3.44)")
        ax.plot(u, th.column("A with absorber (3.43) (psi amplitude)"),
                color=plotting.COLORS[1], label="A with absorber, asymptotic (3.43)")
        us = sim.column(U)
        for tag, color, marker, name in (
                ("no absorber", plotting.COLORS[0], "s", "simulated, no absorber"),
                ("full", plotting.COLORS[1], "o", "simulated, with absorber (full model)")):
            a = sim.column(f"A {tag} (psi amplitude, last window)")
            st = sim.column(f"state {tag}")
            ok, dec = st == "galloping", st == "decayed"
            other = ~(ok | dec)
            if np.any(ok):
                ax.plot(us[ok], a[ok], marker, color=color, mfc="none", ms=5.5,
                        label=f"{name}: settled cycle")
            if np.any(dec):
                ax.plot(us[dec], np.zeros(int(dec.sum())), marker, color=color, ms=4.0,
                        alpha=0.6, label=f"{name}: decayed to rest (drawn at 0)")
            if np.any(other):
                ax.plot(us[other], np.nan_to_num(a[other]), "x", color=color, ms=6,
                        label=f"{name}: not settled (amplitude still changing)")
        if branches is not None:
            draw_branches(ax, branches, color=plotting.COLORS[2],
                          label="with absorber, continued cycles")
        ymax = 1.08 * float(np.nanmax(np.r_[a0, 0.5]))
        for x, color, ls, text, side in (
                (1.0, plotting.COLORS[0], ":", "U = 1: onset without absorber", -1),
                (full.linear_u, "0.25", "--", f"linear first instability U = {full.linear_u:.3f}",
                 -1),
                (full.asymptotic_u, plotting.COLORS[1], ":",
                 f"asymptotic critical U = {full.asymptotic_u:.2f}", -1)):
            ax.axvline(x, color=color, ls=ls, lw=1.1)
            ax.text(x + side * 0.07, 0.36 * ymax, text, rotation=90, fontsize=8,
                    ha="right" if side < 0 else "left", va="center", color=color)
        a_full = sim.column("A full (psi amplitude, last window)")
        top_u = float(us[-1])
        ratio = float(a_full[-1] / amplitude_at(th, top_u))
        if full.u_galloping is not None:
            quiet = "none" if full.u_quiet is None else f"{full.u_quiet:g}"
            ax.text(6.0, 0.015 * ymax,
                    f"simulated onset: at rest at U = {quiet},\n"
                    f"galloping from U = {full.u_galloping:g}: far below\n"
                    f"the asymptotic {full.asymptotic_u:.2f}, which misses\n"
                    "the first instability of the linear analysis;\n"
                    f"at U = {top_u:g} the simulated amplitude is {ratio:.1f} x (3.43)",
                    fontsize=8, va="bottom",
                    bbox={"boxstyle": "round", "fc": "white", "ec": "0.6", "alpha": 0.9})
        ax.set_ylim(-0.02, ymax)
        ax.set_xlim(0.0, float(u[-1]))
        ax.set_xlabel("wind U (1 = galloping onset without absorber)")
        ax.set_ylabel("steady amplitude of $\\psi$ (scaled)")
        ax.set_title(f"Fig. 5: amplitude with and without absorber, Q = {q:g}, "
                     f"$\\beta_2$ = {beta2:g}\nrig simulations: {data.duration:g} $\\tau$ "
                     f"at constant U from $\\psi$ = {data.initial[0]:g}, amplitude over the "
                     f"last {data.window:g} $\\tau$")
        fig.legend(loc="outside lower center", ncols=2, fontsize=7.8)
    return fig


def plot_stability_maps(data: StabilityMaps):
    """The (Q, U) maps side by side, one panel per case."""
    n = len(data.cases)
    fig, axes = plotting.figure(1, n, width=6.4 * n, height=5.8)
    with plotting.style():
        for ax, c in zip(axes, data.cases):
            draw_stability_map(ax, c.map)
            ax.set_title(f"(Q, U) stability map, $\\beta_2$ = {c.map.hopf.beta2:g}, "
                         f"$\\eta_7$ = {c.eta7:.4g}")
    return fig
