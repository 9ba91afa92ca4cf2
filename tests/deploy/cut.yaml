# Deploy test of link cuts (tests/deploy/link_cut.sh): hover, then one end-effector move 4.5-9.5 s
# to the paper's first goal, hold; the paper's noise. The test cuts the link once in hover and
# once during the move.
name: link-cut
description: Hover at z = 1 m, one quintic end-effector move 4.5-9.5 s, hold to 12 s.
duration_s: 12
control_rate_hz: 1000
seed: 5
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:
  mean: 1.0e-3
  std: 5.0e-3
goals:
  # zeta = [0.3, 0.2, 1.2, 0.3, 0.3, -0.3] at hover attitude, as in deploy/scenarios/paper.yaml
  - start_s: 4.5
    duration_s: 5
    position: [0.32372018749440606, 0.27331908231143121, 0.93622627464298169]
    rotation:
      - [0.19888960648378226, -0.93847623504397293, -0.28232123669751763]
      - [0.35704397161736651, -0.19888960648378226, 0.91266780745483911]
      - [-0.91266780745483911, -0.28232123669751763, 0.29552020666133955]
