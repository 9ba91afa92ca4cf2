# Controller profiles: DOb inner loop + per-axis Laguerre MPC (paper section 3; docs/control.md §1-§3).
# Loaded by amsys::control::load_controller_profile(file, name); every key is required and
# unknown keys are refused, naming the key. Units: SI, rad. Axis order q = [x y z psi theta phi
# theta1 theta2]; input order u = [F1 F2 F3 F4 tau_m1 tau_m2]. The source of every value is in
# docs/control.md §3 ("Where each value comes from"); "Table 1" is the paper's. docs/control.md
# explains every change from the paper and shows the designs (amsys-design --profile NAME).
#
# Per axis: mn = DOb nominal inertia Mn_i, dob = DOb bandwidth g_i (Q = g/(s+g)), pole = Laguerre
# scaling pole a = p, terms = b = N, horizon = Tp, alpha = exponential weight, beta = prescribed
# degree of stability. Q_mpc = C^T C and R_mpc = 1 on every axis (Table 1).
profiles:
  paper:
    description: "Table 1 exactly, lpf estimator (unstable on this vehicle, docs/control.md §4)"
    period: 0.001            # s; the paper gives no sampling period; 1 kHz (docs/control.md §1, "Sampling")
    estimator:
      type: lpf                # the paper's pseudo-derivative velocity filter (docs/control.md §2.1)
      velocity_cutoff: [100, 100, 100, 100, 100, 100, 100, 100]   # Table 1 g_vi, rad/s
      measurement_bias: [0, 0, 0, 0, 0, 0, 0, 0]   # the paper does not remove the noise mean
    feedforward: false        # the paper's cost has x_s = [0, 0, r] (eq. 15)
    attitude_reference: small_angle   # eq. (16) as printed
    axes:
      x:
        mn:      1.2     # Table 1 Mn_zeta(1), kg
        dob:     2.4     # Table 1 P_zeta(1), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      y:
        mn:      1.2     # Table 1 Mn_zeta(2), kg
        dob:     2.4     # Table 1 P_zeta(2), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      z:
        mn:      2       # Table 1 Mn_zeta(3), kg
        dob:     14.5    # Table 1 P_zeta(3), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      psi:
        mn:      0.5     # Table 1 Mn_zeta(4), kg m^2
        dob:     0.695   # Table 1 P_zeta(4), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      theta:
        mn:      0.5     # Table 1 Mn_sigma(1), kg m^2
        dob:     1.3     # Table 1 P_sigma(1), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   15      # Table 1 alpha_mpc_sigma, 1/s
        beta:    10      # Table 1 beta_mpc_sigma, 1/s
      phi:
        mn:      0.5     # Table 1 Mn_sigma(2), kg m^2
        dob:     0.76    # Table 1 P_sigma(2), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   15      # Table 1 alpha_mpc_sigma, 1/s
        beta:    10      # Table 1 beta_mpc_sigma, 1/s
      theta1:
        mn:      0.005   # Table 1 Mn_zeta(5), kg m^2
        dob:     19.5    # Table 1 P_zeta(5), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      theta2:
        mn:      0.005   # Table 1 Mn_zeta(6), kg m^2
        dob:     4.5     # Table 1 P_zeta(6), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
    constraints:
      enabled: true            # Table 1 limits inside the MPC (Hildreth QP, docs/control.md §2.4)
      u_min: [0, 0, 0, 0, -0.7, -0.4]   # Table 1 u_min (N, N m)
      u_max: [6, 6, 6, 6, 0.7, 0.4]     # Table 1 u_max (N, N m); 6 N < the 8 N physical rotor limit
      instants: [0]            # Wang's basic scheme: bounds on the applied input only
      rotor_share: [0.4, 0.2, 0.2, 0.2] # [z, psi, theta, phi] shares of each rotor's margin per step; sum 1: jointly feasible (docs/control.md)
      tilt_limit: 0            # rad; the paper bounds only the actuators
      max_sweeps: 80           # Hildreth sweeps (Wang's code uses 38)
      tolerance: 1.0e-8        # Hildreth stop: |d lambda|^2 <= tol max(1, |lambda|^2); 1e-10 doubled the constrained step cost with identical closed-loop results
  paper-stable:
    description: "Table 1 with the x/y loops redesigned slower (beta_xy = 1, pole = alpha + 2 beta) for time-scale separation"
    period: 0.001            # s; as paper
    estimator:
      type: lpf                # the paper's pseudo-derivative velocity filter (docs/control.md §2.1)
      velocity_cutoff: [100, 100, 100, 100, 100, 100, 100, 100]   # Table 1 g_vi, rad/s
      measurement_bias: [0, 0, 0, 0, 0, 0, 0, 0]   # the paper does not remove the noise mean
    feedforward: false        # as paper
    attitude_reference: small_angle   # as paper
    axes:
      x:
        mn:      1.2     # Table 1 Mn_zeta(1), kg
        dob:     2.4     # Table 1 P_zeta(1), rad/s
        pole:    12      # CHANGED from 0.6: alpha + 2 beta, so the MPC delivers the beta = 1 LQR gain [6.15, 12.7, 9.01] (docs/control.md §2.6)
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    1       # CHANGED from 5: time-scale separation from the slow attitude loop (docs/control.md §5)
      y:
        mn:      1.2     # Table 1 Mn_zeta(2), kg
        dob:     2.4     # Table 1 P_zeta(2), rad/s
        pole:    12      # CHANGED from 0.6: alpha + 2 beta, so the MPC delivers the beta = 1 LQR gain [6.15, 12.7, 9.01] (docs/control.md §2.6)
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    1       # CHANGED from 5: time-scale separation from the slow attitude loop (docs/control.md §5)
      z:
        mn:      2       # Table 1 Mn_zeta(3), kg
        dob:     14.5    # Table 1 P_zeta(3), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      psi:
        mn:      0.5     # Table 1 Mn_zeta(4), kg m^2
        dob:     0.695   # Table 1 P_zeta(4), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      theta:
        mn:      0.5     # Table 1 Mn_sigma(1), kg m^2
        dob:     1.3     # Table 1 P_sigma(1), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   15      # Table 1 alpha_mpc_sigma, 1/s
        beta:    10      # Table 1 beta_mpc_sigma, 1/s
      phi:
        mn:      0.5     # Table 1 Mn_sigma(2), kg m^2
        dob:     0.76    # Table 1 P_sigma(2), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   15      # Table 1 alpha_mpc_sigma, 1/s
        beta:    10      # Table 1 beta_mpc_sigma, 1/s
      theta1:
        mn:      0.005   # Table 1 Mn_zeta(5), kg m^2
        dob:     19.5    # Table 1 P_zeta(5), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      theta2:
        mn:      0.005   # Table 1 Mn_zeta(6), kg m^2
        dob:     4.5     # Table 1 P_zeta(6), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
    constraints:
      enabled: true            # Table 1 limits inside the MPC (Hildreth QP, docs/control.md §2.4)
      u_min: [0, 0, 0, 0, -0.7, -0.4]   # Table 1 u_min (N, N m)
      u_max: [6, 6, 6, 6, 0.7, 0.4]     # Table 1 u_max (N, N m); 6 N < the 8 N physical rotor limit
      instants: [0]            # Wang's basic scheme: bounds on the applied input only
      rotor_share: [0.4, 0.2, 0.2, 0.2] # [z, psi, theta, phi] shares of each rotor's margin per step; sum 1: jointly feasible (docs/control.md)
      tilt_limit: 0            # rad; the paper bounds only the actuators
      max_sweeps: 80           # Hildreth sweeps (Wang's code uses 38)
      tolerance: 1.0e-8        # Hildreth stop: |d lambda|^2 <= tol max(1, |lambda|^2); 1e-10 doubled the constrained step cost with identical closed-loop results
  tuned:
    description: "DOb + Laguerre MPC redesigned: kf estimator, feedforward, sigma loop as a whole, LQR-matched poles"
    period: 0.001            # s; as paper
    estimator:
      type: kf                 # per-axis Kalman filter on [q, qd, d] with the known input (docs/control.md §2.1)
      accel_noise: [0, 0, 0, 0, 0, 0, 0, 0]          # (m/s^2)/sqrt(Hz); all model error goes into d
      disturbance_noise: [4, 4, 4, 4, 30, 30, 100, 100]   # random walk of d, (m/s^3)/sqrt(Hz): error poles ~30 rad/s (x y z psi), ~60 (theta phi), ~90 (joints); faster x-z or theta-phi let too much noise into eq. (16) and diverged
      measurement_std: [5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3]   # paper noise std
      measurement_bias: [1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3]   # paper noise mean, removed as a calibrated offset
    feedforward: true        # x_s = [qdd_r, qd_r, q_r] from the quintic (docs/control.md §2.3, §2.7)
    attitude_reference: small_angle   # as paper (docs/control.md §2.5); tilt_limit keeps it in its valid range
    axes:
      x:
        mn:      1.2     # Table 1 Mn_zeta(1), kg
        dob:     2.4     # Table 1 P_zeta(1), rad/s
        pole:    14      # CHANGED: alpha + 2 beta, the LQR-matched design (docs/control.md §2.6)
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    2       # CHANGED: poles near -4, five times below the attitude loop (docs/control.md §6); x-theta cascade damping 0.24 (amsys-design); 3 recovers faster but leaves 0.07, 4 is unstable
      y:
        mn:      1.2     # Table 1 Mn_zeta(2), kg
        dob:     2.4     # Table 1 P_zeta(2), rad/s
        pole:    14      # CHANGED: alpha + 2 beta, the LQR-matched design (docs/control.md §2.6)
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    2       # CHANGED: poles near -4, five times below the attitude loop (docs/control.md §6); x-theta cascade damping 0.24 (amsys-design); 3 recovers faster but leaves 0.07, 4 is unstable
      z:
        mn:      2       # Table 1 Mn_zeta(3), kg
        dob:     14.5    # Table 1 P_zeta(3), rad/s
        pole:    20      # CHANGED: alpha + 2 beta (LQR gain [30, 300, 1000]): the p = 0.6 gain overshoots a step by about 20 % (docs/control.md §2.6)
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      psi:
        mn:      0.5     # Table 1 Mn_zeta(4), kg m^2
        dob:     0.695   # Table 1 P_zeta(4), rad/s
        pole:    0.6     # Table 1 a, 1/s
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # Table 1 beta_mpc_zeta, 1/s
      theta:
        mn:      0.016   # CHANGED: about the true roll/pitch inertia with the arm hanging (docs/model.md §4); the DOb absorbs the payload
        dob:     60      # CHANGED: cancels rotor faults fast; needs Mn ~ M (with Mn >> M a fast DOb destabilises); 30 recovered in 1.4 s
        pole:    35      # CHANGED: alpha + 2 beta, the LQR gain [60, 1200, 8000]
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   15      # Table 1 alpha_mpc_sigma, 1/s
        beta:    10      # Table 1 beta_mpc_sigma, 1/s
      phi:
        mn:      0.016   # CHANGED: about the true roll/pitch inertia with the arm hanging (docs/model.md §4); the DOb absorbs the payload
        dob:     60      # CHANGED: cancels rotor faults fast; needs Mn ~ M (with Mn >> M a fast DOb destabilises); 30 recovered in 1.4 s
        pole:    35      # CHANGED: alpha + 2 beta, the LQR gain [60, 1200, 8000]
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   15      # Table 1 alpha_mpc_sigma, 1/s
        beta:    10      # Table 1 beta_mpc_sigma, 1/s
      theta1:
        mn:      0.005   # Table 1 Mn_zeta(5), kg m^2
        dob:     100     # CHANGED: the payload steps the joint torques; with 30 the joints swing 0.06-0.08 rad at release
        pole:    30      # CHANGED: alpha + 2 beta, the LQR gain of beta = 10
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    10      # CHANGED: joint poles near -20 (with 5: near -10, slower payload recovery)
      theta2:
        mn:      0.005   # Table 1 Mn_zeta(6), kg m^2
        dob:     100     # CHANGED: the payload steps the joint torques; with 30 the joints swing 0.06-0.08 rad at release
        pole:    30      # CHANGED: alpha + 2 beta, the LQR gain of beta = 10
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s (continuous-time reading, docs/control.md §2.6)
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    10      # CHANGED: joint poles near -20 (with 5: near -10, slower payload recovery)
    degradation:               # past the feasibility boundary (docs/control.md §9.5)
      give_up_heading: true    # rotors outside [0, 6] N: the yaw torque gives way first, thrust and roll/pitch kept
      engage_after_s: 0.03     # s of saturation in a row first: transients stay with the last guard (up to 24 ms on held-out/payload-300g.yaml, 1 step with robust on paper.yaml); 0.05 lost rotor1 -50 % at hover
      heading_return_s: 1.0    # s; heading authority climbs back from 0 to 1 in this time once the rotors have room
    constraints:
      enabled: true            # Table 1 limits inside the MPC (Hildreth QP, docs/control.md §2.4)
      u_min: [0, 0, 0, 0, -0.7, -0.4]   # Table 1 u_min (N, N m)
      u_max: [6, 6, 6, 6, 0.7, 0.4]     # Table 1 u_max (N, N m)
      instants: [0, 0.01, 0.03]   # s; also bound the predicted input 10 and 30 ms ahead (docs/control.md §2.4): last-guard clips 0.06 % of steps with [0] only, 0 % with these
      rotor_share: [0.4, 0.2, 0.2, 0.2] # [z, psi, theta, phi] shares of each rotor's margin per step; sum 1: jointly feasible
      tilt_limit: 0.35         # rad; keeps the eq. (16) small-angle reference in its valid range
      max_sweeps: 80           # Hildreth sweeps
      tolerance: 1.0e-8        # Hildreth stop: |d lambda|^2 <= tol max(1, |lambda|^2); 1e-10 doubled the constrained step cost with identical closed-loop results
  robust:
    description: "tuned's architecture told of the rotor lag and the loop delay: lag in the MPC design model and the DOb's force, delay predicted; gains set by the margins of amsys-design (docs/control.md §10)"
    period: 0.001            # s; as paper
    estimator:
      type: kf                 # as tuned; fed with the modelled (lagged, delayed) force (docs/control.md §10.1)
      accel_noise: [0, 0, 0, 0, 0, 0, 0, 0]          # as tuned
      disturbance_noise: [4, 4, 4, 4, 30, 30, 100, 100]   # as tuned
      measurement_std: [5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3, 5.0e-3]   # paper noise std
      measurement_bias: [1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3]   # paper noise mean, removed as a calibrated offset
    feedforward: true        # as tuned
    attitude_reference: small_angle   # as tuned
    actuator_model:            # what the controller is told (docs/control.md §10)
      rotor_lag_ms: 45         # one nominal rotor time constant, between the 25 ms spin-up and 50 ms braking it is built for; 37.5 (the mean) left 15-20 deg less phase on z and theta with the plant's braking lag
      servo_lag_ms: 0          # the servos are taken as fast
      attitude_lag_ms: 120     # x, y: the closed attitude loop as a 120 ms lag in their design model (100 before the search of docs/control.md §10.4); outer cascade phase margin 34 deg with lag and delay (amsys-design, cascade_outer_margins_with_actuator)
      loop_delay_periods: 5    # sensor + command delay the estimate is predicted over and the DOb's force is delayed by
    axes:
      x:
        mn:      1.2     # Table 1 Mn_zeta(1), kg
        dob:     2.4     # Table 1 P_zeta(1), rad/s
        pole:    16      # alpha + 2 beta
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    3       # CHANGED from tuned's 2: with the attitude lag in the design model the cascade keeps 29 deg; faster recovery after the faults
      y:
        mn:      1.2     # Table 1 Mn_zeta(2), kg
        dob:     2.4     # Table 1 P_zeta(2), rad/s
        pole:    16      # alpha + 2 beta
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    3       # as x
      z:
        mn:      1.2     # CHANGED from 2: the true mass; with Mn = 2 and the lag model the loop kept 19 deg without plant lag
        dob:     100     # CHANGED from 14.5 (50 before the search of docs/control.md §10.4): the rotor-3 fault dropped z by 26 mm with 14.5; with Mn = M the DOb can be fast (69 deg without lag, 23 with lag and delay)
        pole:    22      # alpha + 2 beta
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    6       # CHANGED from 5: faster return after the rotor faults
      psi:
        mn:      0.02    # CHANGED from 0.5: the true yaw inertia; Mn = 0.5 (25x M) left no phase with the lag (amsys-design)
        dob:     12      # CHANGED from 0.695 (20 before the search of docs/control.md §10.4): with Mn = M the DOb can be fast
        pole:    13      # alpha + 2 beta
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    1.5     # CHANGED from 5 (2 before the search): 47 deg of phase with lag and delay
      theta:
        mn:      0.016   # as tuned: about the true roll/pitch inertia
        dob:     340     # CHANGED from 60 (250 before the search of docs/control.md §10.4): the lag model slows the rejection of a rotor fault; a faster DOb wins it back (28 deg with lag and delay, 36 without)
        pole:    47      # alpha + 2 beta
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s
        alpha:   15      # Table 1 alpha_mpc_sigma, 1/s
        beta:    16      # CHANGED from 10 (15 before the search): the 4-state design with beta 10 let the rotor-3 fault tilt the body by 0.05 rad
      phi:
        mn:      0.016   # as theta
        dob:     340     # as theta
        pole:    47      # as theta
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s
        alpha:   15      # Table 1 alpha_mpc_sigma, 1/s
        beta:    16      # as theta
      theta1:
        mn:      0.003   # CHANGED from 0.005: near the link's own inertia (0.0028), so the DOb loop crosses over at 54 rad/s instead of 176 (delay margin 13 ms with lag and delay, amsys-design)
        dob:     100     # as tuned
        pole:    22      # alpha + 2 beta
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    6       # CHANGED from 10 (4 before the search of docs/control.md §10.4): with beta 10 the arm kept swinging 20-40 mrad with the body after the rotor faults under the lag (recovery 8.9 s on seed 2, never on inertia-plus-30)
      theta2:
        mn:      0.0012  # CHANGED from 0.005: near the link's own inertia (0.0010); with 0.005 the loop crossed over at 494 rad/s (delay margin 3.1 ms)
        dob:     100     # as tuned
        pole:    20      # alpha + 2 beta
        terms:   6       # Table 1 b
        horizon: 70      # Table 1 Tp, s
        alpha:   10      # Table 1 alpha_mpc_zeta, 1/s
        beta:    5       # CHANGED from 10 (4 before the search): as theta1
    degradation:               # past the feasibility boundary (docs/control.md §9.5)
      give_up_heading: true    # rotors outside [0, 6] N: the yaw torque gives way first, thrust and roll/pitch kept
      engage_after_s: 0.03     # s of saturation in a row first: transients stay with the last guard (up to 24 ms on held-out/payload-300g.yaml, 1 step with robust on paper.yaml); 0.05 lost rotor1 -50 % at hover
      heading_return_s: 1.0    # s; heading authority climbs back from 0 to 1 in this time once the rotors have room
    constraints:
      enabled: true            # as tuned
      u_min: [0, 0, 0, 0, -0.7, -0.4]   # Table 1 u_min (N, N m)
      u_max: [6, 6, 6, 6, 0.7, 0.4]     # Table 1 u_max (N, N m)
      instants: [0, 0.01, 0.03]   # s; as tuned
      rotor_share: [0.4, 0.2, 0.2, 0.2] # as tuned
      tilt_limit: 0.35         # rad; as tuned
      max_sweeps: 80           # Hildreth sweeps
      tolerance: 1.0e-8        # as tuned
