"""Integrator accuracy against a tight-tolerance scipy DOP853 reference."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from seesaw_ros.model.parameters import preset
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.schedule import WindSchedule

from .test_equations import paper_219_220
from .test_simulator import peak_amplitude


@pytest.mark.slow
def test_full_model_steady_amplitude_matches_dop853():
    """Q = 1, U = 8 over 40 000 tau: steady amplitude within 1e-4 of DOP853 (rtol 1e-10).

    The reference runs to 12 000 tau only (its Python right-hand side took 25 s to 40 000):
    the cycle is steady by 5 000 tau (the simulator's amplitude over the 2 000 tau before
    5 000, 10 000, ... 40 000 varies by 1e-6), and the simulator's own last 2 000 tau of
    40 000 are compared with it.
    """
    p, u, T, t_ref = preset("paper"), 8.0, 40000.0, 12000.0
    window = np.arange(T - 2000.0, T, 1.0 / 8.0) + 1.0 / 8.0
    ref = solve_ivp(lambda t, y: paper_219_220(p, u, y), (0.0, t_ref), [0.1, 0, 0, 0],
                    method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=window - (T - t_ref))
    assert ref.success
    sim = Simulator(p, schedule=WindSchedule.constant(u), initial=[0.1, 0, 0, 0]).run(T)
    mine = sim.column("psi")[-window.size:]
    np.testing.assert_allclose(sim.column("t")[-window.size:], window, rtol=0, atol=1e-9)
    a_ref, a_mine = peak_amplitude(ref.y[0]), peak_amplitude(mine)
    assert a_ref > 0.3  # a real limit cycle, not a decayed state
    assert abs(a_mine / a_ref - 1.0) < 1e-4
