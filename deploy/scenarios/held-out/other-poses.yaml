# Held out from the tuning (docs/control.md, "Held-out scenarios"): the tuned gains were chosen on
# deploy/scenarios/paper.yaml only; this scenario varies the goals and arm poses.
# Format: deploy/scenarios/README.md. All times are plant time in seconds.
name: other-poses
description: >-
  Three moves the tuning never saw: arm forward and up, yawed and back, a long low reach; the paper payload and faults.
duration_s: 60
control_rate_hz: 1000
seed: 11
initial_zeta: [0, 0, 1, 0, 0, 0]
noise:
  mean: 1.0e-3
  std: 5.0e-3
goals:
  # arm forward, yawed left: zeta = [-0.2, 0.3, 1.3, -0.5, 0.6, 0.4]
  - start_s: 4
    duration_s: 5
    position: [-0.19491249311132144, 0.43115166717726416, 1.0681988406781189]
    rotation:
      - [-0.09241183097438077, -0.91372417824914, 0.39568697170730366]
      - [0.643101599949833, 0.2486154349241511, 0.7243001433518016]
      - [-0.7601844418546907, 0.32140082700641776, 0.5646424733950354]
  # yawed right, low, elbow the other way: zeta = [0.1, -0.2, 0.9, 0.8, -0.4, -0.6]
  - start_s: 18
    duration_s: 4
    position: [0.21314696945390196, -0.19182258529223994, 0.6614980641415944]
    rotation:
      - [0.6239490404698971, -0.41728307084079186, -0.6607287141379384]
      - [0.1811276049054015, -0.7452528897991766, 0.6417093742397794]
      - [-0.7601844418546907, -0.5200701578014789, -0.3894183423086505]
  # long slow reach, link 1 raised: zeta = [0.4, 0.4, 1.1, 0.0, 0.9, 0.0]
  - start_s: 35
    duration_s: 8
    position: [0.4, 0.5723319201180463, 0.9032458069804539]
    rotation:
      - [0.0, -1.0, 6.123233995736766e-17]
      - [0.7833269096274834, 3.806263289803785e-17, 0.6216099682706644]
      - [-0.6216099682706644, 4.796493962806428e-17, 0.7833269096274834]
  # home: zeta = [0, 0, 1, 0, 0, 0]
  - start_s: 50
    duration_s: 6
    position: [0.0, 0.0, 0.72]
    rotation:
      - [0.0, -1.0, 6.123233995736766e-17]
      - [0.0, 6.123233995736766e-17, 1.0]
      - [-1.0, 0.0, 0.0]
events:
  - {at_s: 12, type: payload_attach, mass_kg: 0.150}
  - {at_s: 22, type: fault, actuator: rotor2, loss: 0.20}
  - {at_s: 30, type: fault, actuator: joint2, loss: 0.25}
  - {at_s: 45, type: payload_release}
