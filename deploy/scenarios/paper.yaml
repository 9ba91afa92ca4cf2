# The reference scenario of docs/control.md §8: the paper's payload and noise facts, plus the fault
# schedule and moves that the paper's text does not give (fixed there, so results compare).
# Format: deploy/scenarios/README.md. All times are plant time in seconds.
name: paper
description: >-
  Hover at z = 1 m with the arm hanging; a quintic end-effector move (5-11 s) and back (60-66 s);
  150 g payload held 15-55 s; rotor 1 to 80 % at 25 s, rotor 3 to 70 % at 35 s, servo 1 to 75 %
  at 45 s, abrupt and staying; noise N(1e-3, (5e-3)^2) on every sample of q.
duration_s: 70
control_rate_hz: 1000
seed: 1
# zeta = [x, y, z, psi, theta1, theta2] (m, rad); theta = phi = 0 and q_dot = 0 at start.
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:            # the paper: Gaussian, mean 1e-3, std 5e-3, on every measured component of q
  mean: 1.0e-3
  std: 5.0e-3
goals:
  # FK at hover attitude of zeta = start + (0.3, 0.2, 0.2, 0.3, 0.3, -0.3), i.e.
  # zeta = [0.3, 0.2, 1.2, 0.3, 0.3, -0.3]; the planner's IK returns that zeta.
  - start_s: 5
    duration_s: 6
    position: [0.32372018749440606, 0.27331908231143121, 0.93622627464298169]
    rotation:
      - [0.19888960648378226, -0.93847623504397293, -0.28232123669751763]
      - [0.35704397161736651, -0.19888960648378226, 0.91266780745483911]
      - [-0.91266780745483911, -0.28232123669751763, 0.29552020666133955]
  # Back to the start: arm hanging below the hovering vehicle (zeta = [0, 0, 1, 0, 0, 0]).
  - start_s: 60
    duration_s: 6
    position: [0, 0, 0.72]
    rotation:
      - [0, -1, 0]
      - [0, 0, 1]
      - [-1, 0, 0]
events:
  - {at_s: 15, type: payload_attach, mass_kg: 0.150}   # the paper: 150 g picked at 15 s
  - {at_s: 25, type: fault, actuator: rotor1, loss: 0.20}  # thrust (and its yaw moment) to 80 %
  - {at_s: 35, type: fault, actuator: rotor3, loss: 0.30}  # to 70 %, rotor 1 still faulty
  - {at_s: 45, type: fault, actuator: joint1, loss: 0.25}  # servo 1 torque constant to 75 %
  - {at_s: 55, type: payload_release}                  # the paper: released at 55 s
