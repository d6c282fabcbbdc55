"""The analysis on a real integration of the 1-DOF galloping model (scipy, slow).

psi'' + psi = eps(-beta1(1-U)psi' + beta1^2 U^2/c1 psi + c3(beta1^2 U^2/c1^2 psi^3
              + 3 beta1 U/c1 psi^2 psi' + 3 psi psi'^2 + c1/(beta1 U) psi'^3)),
integrated with DOP853 at rtol 1e-10 along a staircase, with a kick of 1e-3 on psi' at
every plateau start. Its linear part has the exact rate eps*beta1*(U-1)/2 and frequency
sqrt(1 - eps beta1^2 U^2/c1 - sigma^2); its limit cycle is A0 of eq. (3.44) to O(eps).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from seesaw_ros.analysis import OnsetState, analyze
from tests.core.analysis.synthetic import BETA1, C1, C3, EPS, paper_a0

pytestmark = pytest.mark.slow
DT = 0.125


def integrate(eps: float, plateaus: list[tuple[float, float]], kick: float = 1e-3) -> dict:
    def rhs(u: float):
        def f(_t: float, y: np.ndarray) -> tuple[float, float]:
            p, v = y
            cubic = (BETA1 ** 2 * u ** 2 / C1 ** 2 * p ** 3 + 3 * BETA1 * u / C1 * p ** 2 * v
                     + 3 * p * v ** 2 + C1 / (BETA1 * u) * v ** 3)
            return v, eps * (-BETA1 * (1 - u) * v + BETA1 ** 2 * u ** 2 / C1 * p
                             + C3 * cubic) - p
        return f

    y = np.zeros(2)
    parts, k0 = [], 0
    for u, dwell in plateaus:
        n = round(dwell / DT)
        tk = (k0 + np.arange(n + 1)) * DT
        y = y + np.array((0.0, kick))
        sol = solve_ivp(rhs(u), (tk[0], tk[-1]), y, method="DOP853", rtol=1e-10, atol=1e-13,
                        t_eval=tk)
        parts.append((tk[:-1], sol.y[:, :-1], np.full(n, u)))
        y, k0 = sol.y[:, -1], k0 + n
    t = np.concatenate([p[0] for p in parts])
    state = np.concatenate([p[1] for p in parts], axis=1)
    z = np.zeros_like(t)
    return {"t": t, "psi": state[0], "dpsi": state[1], "w": z, "dw": z,
            "u": np.concatenate([p[2] for p in parts])}


def test_linear_rates_frequencies_and_onset_at_paper_eps() -> None:
    """Plateau rates match eps*beta1*(U-1)/2 within 3e-8 /tau (measured 1e-8, the cubic
    term at A ~ 1e-3), frequencies the exact linear ones within 1e-6, and the onset
    estimate U = 1 within 1e-4 (measured 3e-6)."""
    r = analyze(integrate(EPS, [(0.8, 3000.0), (0.9, 3000.0), (1.1, 3000.0), (1.2, 3000.0)]))
    assert [p.regime for p in r.plateaus] == ["linear"] * 4
    for p in r.plateaus:
        sigma = EPS * BETA1 * (p.u - 1.0) / 2.0
        assert abs(p.growth_rate - sigma) < 3e-8
        omega = math.sqrt(1.0 - EPS * BETA1 ** 2 * p.u ** 2 / C1 - sigma ** 2)
        assert p.frequency == pytest.approx(omega, abs=1e-6)
    (b,) = r.boundaries
    assert (b.method, b.kind, b.direction, b.u_lo, b.u_hi) == (
        "plateau_sigma_interp", "onset", "up", 0.9, 1.1)
    assert b.u == pytest.approx(1.0, abs=1e-4)


def test_galloping_up_and_down_at_twenty_times_eps() -> None:
    """With eps = 0.0266 the oscillator gallops at 1.1 and 1.3 and collapses back at 0.9.
    Saturated amplitudes are within 2 % of A0 (3.44) (measured 0.6 %: the asymptotic
    theory is good to O(eps)); the onset from the linear rates is U = 1 within 1e-3;
    the collapse is bracketed by 0.9 and 1.1."""
    eps = 20 * EPS
    plan = [(0.9, 2000.0), (1.1, 2500.0), (1.3, 2000.0), (1.1, 2000.0), (0.9, 2000.0)]
    r = analyze(integrate(eps, plan))
    assert [str(e.kind) for e in r.events] == ["growing", "galloping", "decaying",
                                               "restabilized"]
    for p in r.plateaus:
        if p.regime == "saturated":
            assert p.amplitude == pytest.approx(paper_a0(p.u), rel=2e-2)
        elif p.regime == "linear":
            assert p.growth_rate == pytest.approx(eps * BETA1 * (p.u - 1) / 2, rel=1.5e-2)
    assert [p.regime for p in r.plateaus][2:4] == ["saturated", "saturated"]
    onset, collapse = r.boundaries
    assert onset.method == "plateau_sigma_interp" and onset.u == pytest.approx(1.0, abs=1e-3)
    assert (collapse.method, collapse.kind, collapse.direction, collapse.u_lo,
            collapse.u_hi) == ("amplitude_collapse", "restabilization", "down", 0.9, 1.1)
    assert r.final_state is OnsetState.RESTABILIZED
