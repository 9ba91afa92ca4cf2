# The base of amsys-envelope (docs/control.md, "Fault envelope"): each point of the sweep adds one
# fault to it. Payload held from 0.5 s, the paper's first move from 1.5 s to 7.5 s, then hover at
# that pose; the paper's noise. Onsets 4.5 s (mid-move) and 10 s (hover) by default.
# Format: deploy/scenarios/README.md. All times are plant time in seconds.
name: envelope
description: >-
  Payload held from 0.5 s; a 6 s end-effector move (the paper's first goal) from 1.5 s; hover at
  the goal pose to 14 s; the paper's noise. amsys-envelope adds one fault per run.
duration_s: 14
control_rate_hz: 1000
seed: 1
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:
  mean: 1.0e-3
  std: 5.0e-3
goals:
  # zeta = [0.3, 0.2, 1.2, 0.3, 0.3, -0.3], as in paper.yaml
  - start_s: 1.5
    duration_s: 6
    position: [0.32372018749440606, 0.27331908231143121, 0.93622627464298169]
    rotation:
      - [0.19888960648378226, -0.93847623504397293, -0.28232123669751763]
      - [0.35704397161736651, -0.19888960648378226, 0.91266780745483911]
      - [-0.91266780745483911, -0.28232123669751763, 0.29552020666133955]
events:
  - {at_s: 0.5, type: payload_attach, mass_kg: 0.150}
