# Hysteresis at Q = 1.022, beta2 = 0.028 with eta7 = 0 (the paper gives no eta7; the
# preset's eta7 = eta1/eta3 gives no hysteresis). The middle Hopf point 5.953 is then
# subcritical: a seesaw galloping from U = 4.1 keeps galloping above 5.953 up to the
# fold of cycles near U = 6.72, where the amplitude collapses; above it the wind is
# quiet; on the way down the trivial state loses stability at 5.953 and the seesaw
# jumps back onto the large cycle.
description: >
  Hysteresis at Q = 1.022, beta2 = 0.028, eta7 = 0: starts on the limit cycle at U = 4.1,
  sweep 4.1 .. 7.5 .. 4.1 with settling plateaus; galloping past 5.953 up to the collapse
  at the fold near 6.72, quiet above it, onset at 5.953 on the way down.
model:
  preset: paper-q1022
  variant: full
  overrides: {eta7: 0.0}
wind:
  # The state at a maximum of psi on the U = 4.1 cycle (theory.orbits.periodic_orbit;
  # amplitude 0.08176, period 6.2686).
  initial: {psi: 0.08176, dpsi: 0.0, w: 1.37825, dw: 0.97402}
  profile:
    type: sweep
    u_lo: 4.1
    u_hi: 7.5
    step: 0.1
    dwell: 30000
    kick: 0.001
    # A level at rest (every cycle below 0.01) is settled too: its linear rate is what
    # the analysis measures there, over 1100 tau after its 400 tau settling time.
    settle: {tol: 5.0e-7, window: 600, every: 200, min_dwell: 1500, rest: 0.01}
analysis: {saturation_rate_max: 1.0e-6}
recording: {storage: mcap, compression: zstd}
