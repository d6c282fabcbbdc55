"""Modal identification against the linear theory's eigenvalues."""

from __future__ import annotations

import numpy as np
import pytest

from seesaw_ros.analysis.modal_id import covariances, identify, random_decrement
from seesaw_ros.analysis.modal_stream import ModalTracker
from seesaw_ros.errors import AnalysisError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.theory.ambient import ambient_response
from seesaw_ros.theory.linear import state_matrix
from seesaw_ros.wind.profiles import Staircase
from seesaw_ros.wind.turbulence import Buffeting, Turbulence

#: (name, parameters, variant, U at about half the first instability).
CASES = [("no_absorber", ModelParameters(), "no_absorber", 0.5),
         ("q1", ModelParameters(q=1.0), "full", 2.7),
         ("q1022", ModelParameters(q=1.022), "full", 2.0)]


def _theory(p: ModelParameters, u: float, variant: str) -> np.ndarray:
    lam = np.linalg.eigvals(state_matrix(p, u, variant=variant))
    lam = lam[lam.imag > 0]
    return lam[np.argsort(-lam.real)]


@pytest.mark.parametrize(("name", "p", "variant", "u"), CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("method", ["ssi_cov", "random_decrement"])
def test_ambient_least_damped_mode_matches_theory(name, p, variant, u, method):
    """From 2e5 tau of ambient response the least-damped sigma is within 15 %, omega 0.5 %."""
    lam = _theory(p, u, variant)
    y = ambient_response(p, u, duration=2e5, dt=0.5, seed=7, variant=variant)
    fit = identify(y, 0.5, method=method)
    md = fit.least_damped
    assert md is not None
    assert md.sigma == pytest.approx(lam[0].real, rel=0.15)
    assert md.omega == pytest.approx(lam[0].imag, rel=0.005)
    assert md.zeta == pytest.approx(-lam[0].real / abs(lam[0]), rel=0.15)
    assert 0 < md.sigma_std < abs(md.sigma)
    if variant == "full" and method == "ssi_cov":
        # Both modes, the absorber-like one too (its rate to 25 %).
        assert len(fit.modes) == 2
        assert fit.modes[1].omega == pytest.approx(lam[1].imag, rel=0.005)
        assert fit.modes[1].sigma == pytest.approx(lam[1].real, rel=0.25)


@pytest.mark.parametrize(("name", "p", "variant", "u"), CASES, ids=[c[0] for c in CASES])
def test_the_rigs_own_turbulence_gives_the_theory_modes_without_kicks(name, p, variant, u):
    """The simulator itself, no kick: 2e5 tau of gusts (I_u 2 % without absorber, 5 % with)
    and the buffeting load (the gusts alone scale the aerodynamic terms, which vanish at
    rest). SSI-cov's least-damped sigma is within 15 % (-10..+7 % measured over two seeds
    and both intensities), its frequency within 0.5 % (0.05 %). The state-matrix fit is left
    out: buffeting is a load the rig does not measure (residual above 1e-3)."""
    lam = _theory(p, u, variant)
    intensity = 0.02 if variant == "no_absorber" else 0.05
    turb = Turbulence(intensity, 1, time_scale=10.0, buffeting=Buffeting(intensity))
    sch = Staircase((u,), 2e5, turbulence=turb).schedule(0.0, u)
    run = Simulator(p, variant=variant, schedule=sch).run(2e5)
    tr = ModalTracker()
    tr.feed(run.samples, run.wind)
    tr.finish()
    (pl,) = tr.plateaus
    assert pl.method == "ssi_cov"
    md = pl.fits[0].least_damped
    assert md is not None
    assert md.sigma == pytest.approx(lam[0].real, rel=0.15)
    assert md.omega == pytest.approx(lam[0].imag, rel=0.005)
    assert pl.state is not None and not pl.state.explained
    assert [f.method for f in pl.fits] == ["ssi_cov", "random_decrement"]


@pytest.mark.parametrize(("name", "p", "variant", "u"), CASES, ids=[c[0] for c in CASES])
def test_free_decay_of_a_kick_gives_both_modes(name, p, variant, u):
    """ERA on a kicked plateau of the nonlinear simulator recovers the eigenvalues to 1e-6."""
    sch = Staircase((u,), 300.0, kick=0.001).schedule(0.0, u)
    rows = Simulator(p, variant=variant, schedule=sch).run(300.0).samples
    y = rows[1::4][:, [1, 3]] if variant == "full" else rows[1::4][:, [1]]
    fit = identify(y, 0.5, method="free_decay")
    lam = _theory(p, u, variant)
    assert len(fit.modes) == lam.size
    for md, ref in zip(fit.modes, lam):
        assert md.sigma == pytest.approx(ref.real, abs=1e-6)
        assert md.omega == pytest.approx(ref.imag, abs=1e-6)


def test_covariances_match_the_direct_sum():
    rng = np.random.default_rng(1)
    y = rng.standard_normal((500, 2))
    r = covariances(y, 5)
    a = y - y.mean(axis=0)
    assert r[3] == pytest.approx(a[3:].T @ a[:-3] / 497)


def test_random_decrement_counts_level_crossings():
    t = np.arange(4000) * 0.5
    y = np.sin(t)[:, None]
    sig, n = random_decrement(y, 20, level=0.0)
    # Two zero crossings per period of 2*pi over 2000 tau (less the signature length).
    assert n == pytest.approx(2 * (2000 - 10) / (2 * np.pi), abs=2)
    assert sig.shape == (20, 1, 1)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"method": "fft"}, "unknown identification method 'fft'"),
    ({"span": 1e6}, "must be in"),
])
def test_bad_options_are_named(kwargs, match):
    with pytest.raises(AnalysisError, match=match):
        identify(np.random.default_rng(0).standard_normal((400, 1)), 0.5, **kwargs)


def test_non_finite_record_is_refused():
    y = np.ones((100, 2))
    y[5, 1] = np.nan
    with pytest.raises(AnalysisError, match="non-finite"):
        identify(y, 0.5)
