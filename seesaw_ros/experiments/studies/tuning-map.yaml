# The absorber's tuning plane: Q over [1.00, 1.04] x beta2 over [0.02, 0.04], 5 x 5 runs of
# one up-and-down sweep each. The linear boundaries of these tunings lie between U = 1.7
# (Q = 1.04) and 10.8; at Q = 1.02 .. 1.04 and small beta2 there are three of them (an
# onset, a re-stabilization, a second onset), elsewhere one. The table puts every located
# boundary beside the linear one; the plot draws them over the theory's (Q, U) map.
description: >
  Tuning map: the paper's model (eta7 = eta1/eta3) over Q = 1.00 .. 1.04 and
  beta2 = 0.02 .. 0.04, each run a sweep U = 1 .. 11.5 .. 1; measured onsets,
  re-stabilizations and collapses against the linear boundaries and the (Q, U) map.
experiment:
  description: >
    Sweep U = 1 .. 11.5 .. 1 in steps of 0.25, 2000 tau per level, across every linear
    boundary of the tunings Q = 1.00 .. 1.04, beta2 = 0.02 .. 0.04.
  model:
    preset: paper
    variant: full
  wind:
    profile: {type: sweep, u_lo: 1.0, u_hi: 11.5, step: 0.25, dwell: 2000, kick: 0.001}
grid:
  Q: {from: 1.0, to: 1.04, num: 5}
  beta2: {from: 0.02, to: 0.04, num: 5}
timeout: 300
