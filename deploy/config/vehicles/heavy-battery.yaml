# Plant vehicle 'heavy-battery': a heavier battery: body mass +15 % (1.055 -> 1.213 kg), inertia scaled with it
# For --plant-vehicle / a scenario's plant.vehicle: the plant flies this vehicle while the
# estimator and the controller keep the nominal deploy/config/vehicle.yaml (docs/model.md §14.4).
# Changed from the nominal file: the lines marked [perturbed].
# Every value names its source:
#   [S] the paper ("Passive fault tolerant control of an aerial manipulation system")
#   [P] the public Pelican model, ETH RotorS pelican.xacro
#       (https://github.com/ethz-asl/rotors_simulator/blob/master/rotors_description/urdf/pelican.xacro)
#   [X] proposed (docs/model.md §2): plausible and self-consistent, not the authors' identified value
# SI units throughout: kg, m, s, N, N·m, rad.

gravity: 9.81                           # [S] m/s², along −z of the world frame

body:                                   # body 0: quadrotor + fixed arm base, CoM at the Σb origin
  mass: 1.21325                         # [perturbed] +15 %: 1.055 kg nominal
  inertia: [0.012075, 0.012075, 0.023]  # [perturbed] +15 % with the mass; nominal Ixx Iyy Izz about the CoM: RotorS diag(0.01, 0.01, 0.02) [P] + base
  inertia_products: [0.0, 0.0, 0.0]     # [X] Ixy Ixz Iyz (optional, default 0)

rotors:                                 # rotor 1 at (+d, 0), 2 at (0, −d), 3 at (−d, 0), 4 at (0, +d) [S] eq. (6)
  arm_length: 0.21                      # [P] d, m
  thrust_coefficient: [9.9865e-6, 9.9865e-6, 9.9865e-6, 9.9865e-6]  # [P] Kf_j, N·s²/rad², F = Kf Ω²  eq. (1)
  drag_coefficient: [1.598e-7, 1.598e-7, 1.598e-7, 1.598e-7]        # [P] Km_j, N·m·s²/rad², M = Km Ω²  eq. (2); γ = Km/Kf = 0.016 m
  thrust_min: 0.0                       # [S] rotors only push
  thrust_max: 8.0                       # [S] identified maximum thrust per rotor, N (Ω_max = √(8/Kf) ≈ 895 rad/s)

servos:
  torque_constant: [1.0, 1.0]           # [X] Kτ1, Kτ2: u5, u6 are joint torques in N·m
  torque_max: [0.7, 0.4]                # [S] HS-5485HB on joint 1, HS-422 on joint 2, N·m (limits ±)

arm:
  base_offset: 0.06                     # [X] d0: Σb origin → joint-1 axis along −z_b, m
  base_rotation: [0, 0, 1,              # [X] R^b_0 (row-major): z0 = x_b (joint-1 axis), x0 = −z_b, y0 = y_b
                  0, 1, 0,
                  -1, 0, 0]
  dh:                                   # [X] standard DH, A_i = Rz(θ_i + theta_offset) Tz(d) Tx(a) Rx(alpha)
    - {theta_offset: 0.0, d: 0.0, a: 0.07, alpha: -1.5707963267948966}  # link 1: L1 = 0.07 m, α1 = −π/2
    - {theta_offset: 0.0, d: 0.0, a: 0.15, alpha: 0.0}                  # link 2: L2 = 0.15 m (L1 + L2 = 0.22 m, reach of [S])
  link1:
    mass: 0.060                         # [X] kg, carries the joint-2 HS-422 (~45 g); arm total 0.2 kg [S]
    com: 0.05                           # [X] lc1: CoM on the link axis, m from joint 1
    inertia: [1.5e-5, 4.0e-5, 4.0e-5]   # [X] about the CoM, DH frame-1 axes (x along the link), kg·m²
  link2:
    mass: 0.085                         # [X] kg, gripper HS-422 + fingers
    com: 0.10                           # [X] lc2: m from joint 2
    inertia: [1.5e-5, 1.6e-4, 1.6e-4]   # [X] about the CoM, DH frame-2 axes; slender rod m·L²/12

payload:
  mass: 0.150                           # [S] point mass at the end-effector point while grasped (15 s … 55 s)

sensors:                                # measured q = true q + N(mean, std²) per component [S]
  noise_mean: 1.0e-3                    # [S] m or rad (one number for all 8, or a list of 8)
  noise_std: 5.0e-3                     # [S] m or rad
