# Deploy test of packet loss and discovery (tests/deploy/loss.sh, unicast.sh, ssh.sh): 12 s of hover with
# the paper's noise; no goal, no payload, no faults.
name: hold
description: Hover at z = 1 m for 12 s.
duration_s: 12
control_rate_hz: 1000
seed: 7
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:
  mean: 1.0e-3
  std: 5.0e-3
