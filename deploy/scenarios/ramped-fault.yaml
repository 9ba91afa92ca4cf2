# Ramped and temporary faults while holding a pose with the payload: rotor 2 loses 40 % over 2 s
# and is repaired later, servo 2 loses 30 % for 5 s, rotor 4's drag ratio doubles.
# Format: README.md beside this file.
name: ramped-fault
description: >-
  Payload 150 g from 2 s; rotor 2 ramps to 60 % over 10-12 s, cleared at 25 s; servo 2 to 70 %
  for 5 s from 15 s; rotor 4 to 90 % with twice the drag ratio from 30 s; a move back at 32 s.
duration_s: 40
control_rate_hz: 1000
seed: 1
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:
  mean: 1.0e-3
  std: 5.0e-3
goals:
  # zeta = [0, 0, 1, 0, 0.3, -0.3]: the arm stretched out, vehicle at the start
  - start_s: 4
    duration_s: 4
    position: [0.044328030999200928, 0.063034599970921409, 0.73622627464298174]
    quaternion_wxyz: [0.6477601033306698, -0.477668244562803, 0.3522398966693302, 0.477668244562803]
  - start_s: 32
    duration_s: 4
    position: [0, 0, 0.72]
    rotation:
      - [0, -1, 0]
      - [0, 0, 1]
      - [-1, 0, 0]
events:
  - {at_s: 2, type: payload_attach, mass_kg: 0.150}
  - {at_s: 10, type: fault, actuator: rotor2, loss: 0.40, ramp_s: 2}
  - {at_s: 15, type: fault, actuator: joint2, loss: 0.30, duration_s: 5}
  - {at_s: 25, type: fault_clear, actuator: rotor2}
  - {at_s: 30, type: fault, actuator: rotor4, loss: 0.10, drag_ratio_gain: 2.0}
