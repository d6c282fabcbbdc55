"""Physical rig parameters and their conversion to the dimensionless groups of the paper.

The definitions are those below (2.12), (2.16) and (2.20) of Lumbantobing (2003):

- a0 = a + m^3 g^2 / k1^2,  a1 = kappa + m^2 g^2 / k1,  R = R1 + l0
- Omega1^2 = a1 / a0,  Omega2^2 = k1 / m,  Q = Omega2 / Omega1,  tau = Omega1 t
- eps = rho d l R1^3 / (2 a0),  mu = U_wind / (Omega1 R1),  U = -c1 mu / beta1
- eps beta1 = b1 / (a0 Omega1),  beta2 = b2 / (m Omega1)
- eps lambda1 = m / a0,  eps lambda2 = 2 m^2 g / (a0 k1),  eps lambda3 = m R / a0,
  eps lambda4 = m g / (a0 Omega1^2),  lambda5 = m g / k1,  lambda6 = g / (2 Omega1^2)
- eta1 = d^2 lambda1, eta2 = d lambda2, eta3 = R lambda3, eta4 = d lambda4,
  eta5 = d lambda5 / R^2, eta6 = d lambda6 / R^2, eta7 = d^2 / R^2,
  c~k = c_k (d/R)^(k-1)   (c~3 = c3 d^2 / R^2)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from seesaw_ros.errors import ParameterError
from seesaw_ros.model.parameters import ModelParameters, parse_cn


@dataclass(frozen=True)
class PhysicalParameters:
    """A real rig, in SI units.

    Attributes:
        a: moment of inertia of seesaw and absorber about the hinge [kg m^2].
        m: absorber mass [kg].
        kappa: rotational spring stiffness [N m/rad].
        k1: absorber spring stiffness [N/m].
        g: gravity [m/s^2].
        R1: hinge to cylinder centre [m].
        l0: cylinder centre to absorber equilibrium [m] (0: absorber at the centre).
        d: characteristic cross-section size [m].
        l: cylinder length [m].
        rho: air density [kg/m^3].
        b1: seesaw damping [N m s/rad].
        b2: absorber damping [N s/m].
        cn: odd C_N(alpha) coefficients (c1, c3, ...) of the section, unscaled.
    """

    a: float
    m: float
    kappa: float
    k1: float
    R1: float
    d: float
    l: float  # noqa: E741 - the paper's symbol for the length
    b1: float
    b2: float
    g: float = 9.81
    l0: float = 0.0
    rho: float = 1.2
    cn: tuple[float, ...] = field(default=(-3.0, 5.867))

    def __post_init__(self) -> None:
        positive = ("a", "m", "k1", "R1", "d", "l", "b1", "rho")
        non_negative = ("kappa", "b2", "g")
        for name in (*positive, *non_negative, "l0"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                msg = f"physical parameter {name!r} must be a finite number, got {v!r}"
                raise ParameterError(msg)
            if name in positive and v <= 0:
                msg = f"physical parameter {name!r} = {v!r} is out of range (allowed: > 0)"
                raise ParameterError(msg)
            if name in non_negative and v < 0:
                msg = f"physical parameter {name!r} = {v!r} is out of range (allowed: >= 0)"
                raise ParameterError(msg)
        object.__setattr__(self, "cn", parse_cn(self.cn))
        if self.R <= 0:
            msg = f"physical parameter 'l0' = {self.l0!r} is out of range (allowed: R1 + l0 > 0)"
            raise ParameterError(msg)

    @property
    def R(self) -> float:
        """Hinge to absorber equilibrium, R1 + l0 [m]."""
        return self.R1 + self.l0

    @property
    def a0(self) -> float:
        """Effective inertia a + m^3 g^2 / k1^2 [kg m^2]."""
        return self.a + self.m**3 * self.g**2 / self.k1**2

    @property
    def a1(self) -> float:
        """Effective stiffness kappa + m^2 g^2 / k1 [N m]."""
        return self.kappa + self.m**2 * self.g**2 / self.k1

    @property
    def omega1(self) -> float:
        """Seesaw natural frequency sqrt(a1/a0) [rad/s]; tau = Omega1 t."""
        return math.sqrt(self.a1 / self.a0)

    @property
    def omega2(self) -> float:
        """Absorber natural frequency sqrt(k1/m) [rad/s]."""
        return math.sqrt(self.k1 / self.m)

    @property
    def eps(self) -> float:
        """rho d l R1^3 / (2 a0)."""
        return self.rho * self.d * self.l * self.R1**3 / (2.0 * self.a0)

    def lambdas(self) -> tuple[float, float, float, float, float, float]:
        """lambda1 ... lambda6 of (2.15)-(2.16)."""
        eps, a0, m, g, k1, w1 = self.eps, self.a0, self.m, self.g, self.k1, self.omega1
        return (
            m / (a0 * eps),
            2.0 * m**2 * g / (a0 * k1 * eps),
            m * self.R / (a0 * eps),
            m * g / (a0 * w1**2 * eps),
            m * g / k1,
            g / (2.0 * w1**2),
        )

    def dimensionless(self, *, u_min: float = 0.05) -> ModelParameters:
        """The dimensionless parameter set of (2.19)-(2.20)."""
        lam1, lam2, lam3, lam4, lam5, lam6 = self.lambdas()
        d, R = self.d, self.R
        return ModelParameters(
            eps=self.eps,
            beta1=self.b1 / (self.a0 * self.omega1 * self.eps),
            beta2=self.b2 / (self.m * self.omega1),
            q=self.omega2 / self.omega1,
            eta1=d**2 * lam1,
            eta2=d * lam2,
            eta3=R * lam3,
            eta4=d * lam4,
            eta5=d * lam5 / R**2,
            eta6=d * lam6 / R**2,
            eta7=d**2 / R**2,
            cn=tuple(c * (d / R) ** (2 * i) for i, c in enumerate(self.cn)),
            u_min=u_min,
        )

    def wind_speed(self, u: float) -> float:
        """Wind speed [m/s] of dimensionless wind U: V = mu Omega1 R1, mu = -beta1 U / c1."""
        beta1 = self.b1 / (self.a0 * self.omega1 * self.eps)
        return -beta1 * u / self.cn[0] * self.omega1 * self.R1

    def reduced_wind(self, speed: float) -> float:
        """Dimensionless wind U of a wind speed [m/s]; inverse of :meth:`wind_speed`."""
        return speed / self.wind_speed(1.0)
