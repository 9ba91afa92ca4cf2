# Held out from the tuning (docs/control.md, "Held-out scenarios"): the tuned gains were chosen on
# deploy/scenarios/paper.yaml only; this scenario varies the payload: 300 g, twice the paper's.
# Format: deploy/scenarios/README.md. All times are plant time in seconds.
name: payload-300g
description: >-
  The paper moves and faults with a 300 g payload held 15-55 s.
duration_s: 70
control_rate_hz: 1000
seed: 11
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:
  mean: 1.0e-3
  std: 5.0e-3
goals:
  # the paper move: zeta = [0.3, 0.2, 1.2, 0.3, 0.3, -0.3]
  - start_s: 5
    duration_s: 6
    position: [0.32372018749440606, 0.2733190823114312, 0.9362262746429817]
    rotation:
      - [0.19888960648378226, -0.9384762350439729, -0.2823212366975176]
      - [0.3570439716173665, -0.1988896064837822, 0.9126678074548391]
      - [-0.9126678074548391, -0.28232123669751763, 0.29552020666133955]
  # back: zeta = [0, 0, 1, 0, 0, 0]
  - start_s: 60
    duration_s: 6
    position: [0.0, 0.0, 0.72]
    rotation:
      - [0.0, -1.0, 6.123233995736766e-17]
      - [0.0, 6.123233995736766e-17, 1.0]
      - [-1.0, 0.0, 0.0]
events:
  - {at_s: 15, type: payload_attach, mass_kg: 0.300}
  - {at_s: 25, type: fault, actuator: rotor1, loss: 0.20}
  - {at_s: 35, type: fault, actuator: rotor3, loss: 0.30}
  - {at_s: 45, type: fault, actuator: joint1, loss: 0.25}
  - {at_s: 55, type: payload_release}
