# Safe envelope expansion at Q = 1, beta2 = 0.028 (linear onset U = 5.463) in 5 % gusts:
# the wind steps up from well below the onset only while the onset predicted from the
# modes identified so far leaves a 3 % margin, then holds the last cleared level.
description: >
  Envelope clearance at Q = 1, beta2 = 0.028 with 5 % von Karman turbulence (T_L = 10 tau)
  and a 0.001 kick per level: levels 3.0, 3.25, ... entered while U <= 0.97 x the predicted
  critical U; the experiment JSON lists every prediction (after_u, predicted_u, low, high,
  method), the envelope's decisions and whether the linear prediction can apply here.
model:
  preset: paper
  variant: full
  overrides: {q: 1.0, beta2: 0.028}
wind:
  profile:
    type: envelope
    u_start: 3.0
    u_max: 8.0
    step: 0.25
    dwell: 2000
    kick: 0.001
    fraction: 0.97
    after: hold
    hold: 2000
    turbulence: {intensity: 0.05, time_scale: 10.0, seed: 11, model: von_karman}
analysis: {}
recording: {storage: mcap, compression: zstd}
