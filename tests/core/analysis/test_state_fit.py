"""The state matrix fitted to the measured state and wind against the linear theory."""

from __future__ import annotations

import numpy as np
import pytest

from seesaw_ros.analysis.state_fit import StateAccumulator, pooled_matrix
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.theory.linear import state_matrix
from seesaw_ros.wind.profiles import Staircase
from seesaw_ros.wind.turbulence import Turbulence

P = ModelParameters(q=1.022)
LEVELS = (2.0, 2.5, 3.0, 3.4)


def _fits(turbulence: Turbulence | None):
    sch = Staircase(LEVELS, 500.0, kick=0.001, turbulence=turbulence).schedule(0.0, LEVELS[0])
    run = Simulator(P, schedule=sch).run(500.0 * len(LEVELS))
    fits = []
    for u in LEVELS:
        m = run.samples[:, 5] == u
        acc = StateAccumulator(u, 0.125)
        acc.feed(run.samples[m, 1:5], run.wind[m])
        fits.append(acc.close())
    return fits


@pytest.mark.parametrize("turbulence", [None, Turbulence(0.05, 7, time_scale=10.0)],
                         ids=["smooth", "gusts"])
def test_each_plateau_gives_the_theory_state_matrix(turbulence):
    """Kicked plateaus: every entry within 5e-5 (smooth: the derivative stencil's h^4 error,
    2.6e-5 measured) or 2e-3 (5 % measured gusts) of the
    largest, and the least-damped rate within 1e-4 (1.6e-5 measured) or 1e-3 relative."""
    tol, sig_tol = (5e-5, 1e-4) if turbulence is None else (2e-3, 1e-3)
    for f in _fits(turbulence):
        ref = state_matrix(P, f.u, variant="full")
        assert np.max(np.abs(f.a - ref)) < tol * np.max(np.abs(ref))
        sig = np.linalg.eigvals(ref).real.max()
        assert f.fit.modes[0].sigma == pytest.approx(sig, rel=sig_tol)
        assert f.explained


def test_the_pooled_fit_extrapolates_the_state_matrix_beyond_the_plateaus():
    """Fitted on U = 2 .. 3.4 (smooth), A(U) at U = 4.5 matches the theory to 5e-5."""
    fits = _fits(None)
    a0, a2, a1 = pooled_matrix(np.sum([np.sum(f.grams, axis=0) for f in fits], axis=0))
    u = 4.5
    ref = state_matrix(P, u, variant="full")
    assert np.max(np.abs(a0 + u * u * a2 + u * a1 - ref)) < 5e-5 * np.max(np.abs(ref))


def test_the_interval_quantile_is_students_t_at_the_segments_degrees_of_freedom():
    from scipy.stats import t

    from seesaw_ros.analysis.state_fit import SEGMENTS, T975

    assert T975 == pytest.approx(t.ppf(0.975, SEGMENTS - 1), rel=1e-12)
