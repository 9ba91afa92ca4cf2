# A short run with a goal, a payload and a fault for the secure lockstep tests (6 s): long enough
# that the supervisor's scheduled events travel the secure topics and change the loop, short enough
# for CI (tests/security/test_secure_lockstep.cpp). Format: deploy/scenarios/README.md.
name: short-events
description: Hover, a 3 s move to the paper's first goal, payload at 1 s, rotor 1 fault 2-4 s, release at 5 s.
duration_s: 6
control_rate_hz: 1000
seed: 3
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:
  mean: 1.0e-3
  std: 5.0e-3
goals:
  # zeta = [0.3, 0.2, 1.2, 0.3, 0.3, -0.3] at hover attitude, as in deploy/scenarios/paper.yaml
  - start_s: 0.5
    duration_s: 3
    position: [0.32372018749440606, 0.27331908231143121, 0.93622627464298169]
    rotation:
      - [0.19888960648378226, -0.93847623504397293, -0.28232123669751763]
      - [0.35704397161736651, -0.19888960648378226, 0.91266780745483911]
      - [-0.91266780745483911, -0.28232123669751763, 0.29552020666133955]
events:
  - {at_s: 1, type: payload_attach, mass_kg: 0.150}
  - {at_s: 2, type: fault, actuator: rotor1, loss: 0.20}
  - {at_s: 4, type: fault_clear, actuator: rotor1}
  - {at_s: 5, type: payload_release}
