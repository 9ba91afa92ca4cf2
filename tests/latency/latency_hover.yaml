# Latency test: 4 s of hover at z = 1 m, no goal, no event: the loop alone, as short as a realtime
# run through the launcher, recorder and report can be.
name: latency-hover
description: 4 s hover at 1 m; the realtime loop alone, for its latency figures.
duration_s: 4
control_rate_hz: 1000
seed: 3
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:
  mean: 1.0e-3
  std: 5.0e-3
