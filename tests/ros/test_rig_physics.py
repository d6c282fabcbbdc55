"""The live rig reproduces the paper's linear theory (real node processes, real DDS)."""

import math

import pytest

from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.asymptotic import amplitude_no_absorber
from seesaw_ros.theory.linear import stability_boundaries

from .rig import run_experiment, running_rig

pytestmark = pytest.mark.ros


def boundaries(client, kind, direction):
    return [e for e in client.events
            if e["type"] == "boundary" and e["kind"] == kind and e["direction"] == direction]


def test_no_absorber_onset_and_galloping_amplitudes(tmp_path):
    """Staircase 0.5 -> 2.0: onset within 0.05 of U = 1, galloping amplitudes within 2 % of A0."""
    with running_rig(tmp_path, parameters={"simulator": {"variant": "no_absorber"}}) as (_, c):
        run_experiment(c, {"type": "staircase", "u_start": 0.5, "u_stop": 2.0, "step": 0.1,
                           "dwell": 4000, "kick": 0.001})
        onsets = boundaries(c, "onset", "up")
        assert len(onsets) == 1
        assert onsets[0]["method"] == "plateau_sigma_interp"
        assert abs(onsets[0]["u"] - 1.0) < 0.05
        assert onsets[0]["u_lo"] <= 1.0 <= onsets[0]["u_hi"]
        galloping = [p for p in c.plateaus if p["regime"] == "saturated"]
        assert len(galloping) >= 3, c.plateaus
        p = preset("paper")
        for plateau in galloping:
            a0 = float(amplitude_no_absorber(p, plateau["u"]))
            assert plateau["amplitude"] == pytest.approx(a0, rel=0.02), plateau
        assert any(e["type"] == "transition" and e["kind"] == "galloping" for e in c.events)


def test_restabilizing_absorber_up_and_down(tmp_path):
    """Q = 1.022, beta2 = 0.028, sweep 3 -> 10 -> 3: boundaries at the linear theory's U1, U2, U3.

    On the way up every boundary is found from plateau growth rates (no ramp delay). On the
    way down the galloping branch from U = 10 decays slowly near U3 (critical slowing
    down), so its loss is bracketed by amplitude collapse one plateau below U3; U2 and U1
    are again found from growth rates.
    """
    theory = [b.u for b in stability_boundaries(preset("paper-q1022"), u_max=12.0)]
    assert theory == pytest.approx([4.048, 5.953, 8.507], abs=1e-3)
    with running_rig(tmp_path, parameters={"simulator": {"q": 1.022}}) as (_, c):
        run_experiment(c, {"type": "sweep", "u_lo": 3.0, "u_hi": 10.0, "step": 0.25,
                           "dwell": 2000, "kick": 0.001}, timeout=180)
        up_on = boundaries(c, "onset", "up")
        assert [e["u"] for e in up_on] == pytest.approx([theory[0], theory[2]], abs=0.1)
        assert all(e["method"] == "plateau_sigma_interp" for e in up_on)
        up_re = boundaries(c, "restabilization", "up")
        assert [e["u"] for e in up_re] == pytest.approx([theory[1]], abs=0.1)
        # Kinds are named along the leg: going down, the trivial state regains stability
        # at U3 and U1 and loses it at U2.
        down_on = boundaries(c, "onset", "down")
        assert [e["u"] for e in down_on] == pytest.approx([theory[1]], abs=0.1)
        # All three Hopf points of the preset are supercritical: no onset is a jump.
        assert not [e for e in c.events if e["type"] == "boundary" and e["kind"] == "jump"]
        down_re = sorted(boundaries(c, "restabilization", "down"), key=lambda e: e["u"])
        assert down_re[0]["u"] == pytest.approx(theory[0], abs=0.1)
        # What the simulation shows at U3 on the way down: the limit cycle outlives the
        # linear boundary by one plateau (slow decay), reported as amplitude collapse; it
        # shrank into the Hopf point, so it is a restabilization, not a collapse (fold).
        assert down_re[-1]["method"] == "amplitude_collapse"
        assert down_re[-1]["u_lo"] < theory[2] < down_re[-1]["u_hi"] + 0.25
        assert not boundaries(c, "collapse", "down")
        kinds = [e["kind"] for e in c.events if e["type"] == "transition"]
        assert "galloping" in kinds and ("restabilized" in kinds or "quiet" in kinds)
        for e in c.events:
            assert math.isfinite(e.get("u") or 0.0) and e.get("t") is not None
