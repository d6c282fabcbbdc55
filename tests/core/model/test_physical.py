"""Physical rig parameters to dimensionless groups, checked against hand computation."""

import math

import pytest

from seesaw_ros.errors import ParameterError
from seesaw_ros.model.physical import PhysicalParameters

RIG = dict(a=0.8, m=0.05, kappa=40.0, k1=80.0, R1=0.4, d=0.05, l=0.6, b1=0.02, b2=0.03,
           g=9.81, l0=0.02, rho=1.2, cn=(-3.0, 20.0))


def test_each_definition_matches_a_hand_computation():
    """Each group follows the paper's definition (values computed by hand below)."""
    r = PhysicalParameters(**RIG)
    a, m, kap, k1, R1, d, l, b1, b2, g, l0, rho = (RIG[k] for k in (  # noqa: E741
        "a", "m", "kappa", "k1", "R1", "d", "l", "b1", "b2", "g", "l0", "rho"))
    R = R1 + l0
    a0 = a + m**3 * g**2 / k1**2
    a1 = kap + m**2 * g**2 / k1
    w1 = math.sqrt(a1 / a0)
    w2 = math.sqrt(k1 / m)
    eps = rho * d * l * R1**3 / (2 * a0)
    lam = [m / a0 / eps, 2 * m**2 * g / (a0 * k1) / eps, m * R / a0 / eps,
           m * g / (a0 * w1**2) / eps, m * g / k1, g / (2 * w1**2)]
    p = r.dimensionless()
    hand = {
        "eps": eps, "beta1": b1 / (a0 * w1) / eps, "beta2": b2 / (m * w1), "q": w2 / w1,
        "eta1": d**2 * lam[0], "eta2": d * lam[1], "eta3": R * lam[2], "eta4": d * lam[3],
        "eta5": d / R**2 * lam[4], "eta6": d / R**2 * lam[5], "eta7": d**2 / R**2,
    }
    for key, value in hand.items():
        assert getattr(p, key) == pytest.approx(value, rel=1e-12), key
    assert p.c1 == -3.0
    assert p.c3 == pytest.approx(20.0 * d**2 / R**2, rel=1e-12)
    assert p.eta7 == pytest.approx(p.eta1 / p.eta3, rel=1e-12)
    assert (r.a0, r.a1, r.omega1, r.omega2) == pytest.approx((a0, a1, w1, w2), rel=1e-12)
    # V = mu Omega1 R1 with mu = -beta1 U / c1
    assert r.wind_speed(1.0) == pytest.approx(hand["beta1"] / 3.0 * w1 * R1, rel=1e-12)
    assert r.reduced_wind(r.wind_speed(4.2)) == pytest.approx(4.2, rel=1e-12)


@pytest.mark.parametrize(("key", "value", "match"), [
    ("m", -0.1, r"'m' = -0.1 is out of range \(allowed: > 0\)"),
    ("b2", -1.0, r"'b2' = -1.0 is out of range \(allowed: >= 0\)"),
    ("a", math.nan, r"'a' must be a finite number"),
    ("l0", -0.5, r"R1 \+ l0 > 0"),
])
def test_bad_physical_values_raise(key, value, match):
    """Negative masses, damping and NaN are rejected with the parameter named."""
    with pytest.raises(ParameterError, match=match):
        PhysicalParameters(**{**RIG, key: value})
