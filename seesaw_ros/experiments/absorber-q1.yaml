# Figure 5 of the paper: Q = 1, beta2 = 0.028. Linear onset at U = 5.463, far above the
# no-absorber onset; the asymptotic analysis predicts a different critical U.
description: >
  Absorber tuned at Q = 1, beta2 = 0.028 (the paper's Figure 5): staircase U = 4 .. 12;
  onset at the linear boundary U = 5.463 and galloping amplitudes against A(U) of (3.43).
model:
  preset: paper
  variant: full
  overrides: {q: 1.0, beta2: 0.028}
wind:
  profile: {type: staircase, u_start: 4.0, u_stop: 12.0, step: 0.5, dwell: 3000, kick: 0.001}
analysis: {}
recording: {storage: mcap, compression: zstd}
