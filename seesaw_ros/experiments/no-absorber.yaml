# The paper's 1-DOF case: the seesaw without absorber gallops from U = 1 on, with the
# limit-cycle amplitude A0(U) of (3.44).
description: >
  No absorber (1-DOF seesaw): staircase U = 0.5 .. 2.0; onset at U = 1 and saturated
  amplitudes against A0(U) of (3.44).
model:
  preset: paper
  variant: no_absorber
wind:
  # Rates near U = 1 are ~1e-4 /tau, so each level dwells 4000 tau; the kick at the
  # start of each level seeds the motion the analysis measures.
  profile: {type: staircase, u_start: 0.5, u_stop: 2.0, step: 0.1, dwell: 4000, kick: 0.001}
analysis: {}
recording: {storage: mcap, compression: zstd}
