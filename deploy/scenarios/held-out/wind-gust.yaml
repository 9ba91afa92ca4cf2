# Held out from the tuning (docs/control.md, "Held-out scenarios"): the tuned gains were chosen on
# deploy/scenarios/paper.yaml only; this scenario varies an external disturbance: a wind gust and a steady side wind.
# Format: deploy/scenarios/README.md. All times are plant time in seconds.
name: wind-gust
description: >-
  Hover and the paper move; a 1.5 N gust along world x at 15 s (0.5 s up, 1 s held, 0.5 s down), a 0.8 N steady side wind along y from 25 s, a 0.02 N m yaw torque step at 35 s; rotor 1 to 80 % at 30 s.
duration_s: 45
control_rate_hz: 1000
seed: 11
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:
  mean: 1.0e-3
  std: 5.0e-3
plant:
  wrenches:
    - {start_s: 15, rise_s: 0.5, hold_s: 1.0, fall_s: 0.5, force: [1.5, 0, 0]}   # gust
    - {start_s: 25, rise_s: 1.0, force: [0, 0.8, 0]}                             # side wind
    - {start_s: 35, torque: [0, 0, 0.02]}                                        # yaw torque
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
  - start_s: 38
    duration_s: 6
    position: [0.0, 0.0, 0.72]
    rotation:
      - [0.0, -1.0, 6.123233995736766e-17]
      - [0.0, 6.123233995736766e-17, 1.0]
      - [-1.0, 0.0, 0.0]
events:
  - {at_s: 30, type: fault, actuator: rotor1, loss: 0.20}
