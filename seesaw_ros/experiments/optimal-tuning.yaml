# The absorber tuning (Q, beta2) that puts the first linear instability at the highest
# wind (theory.optimum.optimal_tuning, computed when the file is loaded): about
# Q = 1.0215, beta2 = 0.030, first instability U = 8.41.
description: >
  Optimally tuned absorber (Q, beta2 from the theory's optimum, computed at load time):
  staircase U = 7 .. 10 across the highest first instability, about U = 8.41.
model:
  preset: paper
  variant: full
  tuning: optimum
wind:
  profile: {type: staircase, u_start: 7.0, u_stop: 10.0, step: 0.25, dwell: 3000, kick: 0.001}
analysis: {}
recording: {storage: mcap, compression: zstd}
