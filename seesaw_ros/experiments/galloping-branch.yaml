# The galloping branch of Q = 1.022, beta2 = 0.028 (preset, eta7 = eta1/eta3), measured
# where the 'restabilization' experiment never saturates: the seesaw starts on the limit
# cycle at U = 4.1 and the wind goes up to 5.9 and back in steps of 0.1. Each level lasts
# until its amplitude has settled (|sigma| <= 5e-7 /tau over the last 600 tau, checked
# every 200 tau from 1000 tau on), at most 30000 tau: near the Hopf points 4.048 and 5.953
# the cycle attracts at only ~1e-5 /tau, elsewhere a level settles in 5000-20000 tau.
description: >
  Galloping branch at Q = 1.022, beta2 = 0.028 (preset): starts on the limit cycle at
  U = 4.1, sweep 4.1 .. 5.9 .. 4.1 with settling plateaus; saturated amplitudes against
  the continued branch of limit cycles.
model:
  preset: paper-q1022
  variant: full
wind:
  # The state at a maximum of psi on the U = 4.1 cycle (theory.orbits.periodic_orbit;
  # amplitude 0.05462, period 6.2682).
  initial: {psi: 0.05462, dpsi: 0.0, w: 0.92124, dw: 0.6555}
  profile:
    type: sweep
    u_lo: 4.1
    u_hi: 5.9
    step: 0.1
    dwell: 30000
    kick: 0.001
    settle: {tol: 5.0e-7, window: 600, every: 200, min_dwell: 1000}
# A plateau counts as saturated only when its envelope is as flat as a settled level's.
analysis: {saturation_rate_max: 1.0e-6}
recording: {storage: mcap, compression: zstd}
