# Figure 3(b) of the paper: Q = 1.022, beta2 = 0.028 has three linear boundaries,
# U1 = 4.048 (onset), U2 = 5.953 (re-stabilization), U3 = 8.507 (onset). The sweep goes
# up and back down across all three.
description: >
  Absorber at Q = 1.022, beta2 = 0.028 (Figure 3(b)): sweep U = 3 .. 10 .. 3 across the
  linear boundaries 4.048 (onset), 5.953 (re-stabilization) and 8.507 (onset).
model:
  preset: paper-q1022
  variant: full
wind:
  profile: {type: sweep, u_lo: 3.0, u_hi: 10.0, step: 0.25, dwell: 2000, kick: 0.001}
analysis: {}
recording: {storage: mcap, compression: zstd}
