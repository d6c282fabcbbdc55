# The absorber tuning (Q, beta2) that puts the first linear instability at the highest
# wind (theory.optimum.optimal_tuning, computed when the file is loaded): about
# Q = 1.0215, beta2 = 0.030, first instability U = 8.41. That optimum sits on a cliff: at
# U = 5.03 the trivial state is marginal there (growth rate -1e-12 /tau), and mistuning Q
# by +1e-5 opens an unstable window 4.93..5.14 (`seesaw-rig theory --optimum`). The
# staircase therefore starts at U = 4, below that window, so a run shows the near-zero
# decay around U = 5 as well as the onset at 8.41.
description: >
  Optimally tuned absorber (Q, beta2 from the theory's optimum, computed at load time):
  staircase U = 4 .. 10 through the marginal band near U = 5.03, where the optimum sits on
  the cliff (a mistuning of 1e-5 in Q opens an unstable window there), and across the
  highest first instability, about U = 8.41.
model:
  preset: paper
  variant: full
  tuning: optimum
wind:
  profile: {type: staircase, u_start: 4.0, u_stop: 10.0, step: 0.25, dwell: 3000, kick: 0.001}
analysis: {}
recording: {storage: mcap, compression: zstd}
