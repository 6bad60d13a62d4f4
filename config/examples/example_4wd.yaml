# tcestd vehicle configuration: an example four-wheel-drive pickup.
#
# Values from the dissertation cite their table; values it does not give are marked
# "assumed" and are plausible for a 2,949 kg 4WD vehicle (docs/parameters.md checks each by
# its consequence). Every parameter carries its unit in its name.

dbc: example_4wd.dbc            # relative to this file; a list for several files

can:
  interfaces: [can0]

tick:
  period_ms: 10                 # fixed period in log time (100 Hz, as the text's data)
  max_gap_s: 5                  # longer silences in a log are skipped, not ticked through
  # trigger: {message: WHEEL_SPEEDS}   # or tick on each arrival of a frame instead

inputs:
  # By DBC message and signal (period from GenMsgCycleTime, timeout 10 periods by default).
  wheel_speed_fl: {message: WHEEL_SPEEDS, signal: WHL_SPD_FL}
  wheel_speed_fr: {message: WHEEL_SPEEDS, signal: WHL_SPD_FR}
  wheel_speed_rl: {message: WHEEL_SPEEDS, signal: WHL_SPD_RL}
  wheel_speed_rr: {message: WHEEL_SPEEDS, signal: WHL_SPD_RR}
  accel_x: {message: VEH_DYNAMICS, signal: LONG_ACCEL, timeout_ms: 50}
  yaw_rate: {message: VEH_DYNAMICS, signal: YAW_RATE}
  steering_angle: {message: VEH_DYNAMICS, signal: STEER_ANGLE}
  engine_torque: {message: ENGINE, signal: ENG_TORQUE}
  torque_ratio: {message: ENGINE, signal: TORQUE_RATIO}
  gear: {message: ENGINE, signal: GEAR}
  # A bus without a torque ratio: torque_ratio absent, these three and vehicle.converter
  # (docs/configuration.md, "The converter characteristic").
  # engine_speed: {message: TRANS_SPEEDS, signal: ENG_SPEED}
  # turbine_speed: {message: TRANS_SPEEDS, signal: TURBINE_SPEED}
  # converter_locked: {message: TRANS_SPEEDS, signal: TCC_LOCKED}
  motor_voltage: {message: TC_ACTUATOR, signal: MOTOR_VOLTAGE}
  cam_position: {message: TC_ACTUATOR, signal: CAM_POSITION}
  motor_brake: {message: TC_ACTUATOR, signal: MOTOR_BRAKE}
  tire_pressure_front: {message: TIRE_PRESSURE, signal: TP_FRONT, timeout_ms: 3000}
  tire_pressure_rear: {message: TIRE_PRESSURE, signal: TP_REAR, timeout_ms: 3000}
  # By hand, when no DBC describes the signal: the DBC conventions for start bit and order.
  brake_switch:
    id: 0x0C0
    start_bit: 48
    length: 1
    byte_order: intel
    signed: false
    factor: 1
    offset: 0
    unit: "1"
    period_ms: 10
    timeout_ms: 100

# Message integrity (docs/configuration.md): this vehicle's ECUs send no counters or
# checksums, so none is checked. A bus that carries them lists them, e.g. a 4-bit counter and
# a CRC-8 SAE J1850 in the bytes ENGINE leaves free:
# integrity:
#   - message: ENGINE
#     counter: {start_bit: 40, length: 4}
#     checksum: {algorithm: crc8_sae_j1850, start_bit: 56, length: 8, data_id: 0x1A0}

vehicle:
  name: example-4wd-pickup
  mass_kg: 2949                  # Table 4.1
  cg_to_front_axle_m: 1.60       # assumed
  cg_to_rear_axle_m: 1.95        # assumed (wheelbase 3.55 m)
  front_diff_ratio: 3.09         # i_fd, Table 4.1
  rear_diff_ratio: 3.09          # i_rd, Table 4.1
  front_inertia_kgm2: 1.6        # J_f, Table 4.1
  rear_inertia_kgm2: 1.6         # J_r, assumed equal to J_f (the text gives none)
  engine_torque_scale: 1.0       # T_to = scale * reported engine torque * ratio; calibrated (docs/torque.md)
  drag_product_kg_per_m: 0.7965  # C_a rho_a A_a, Table 4.1
  rolling_a: 0.0136              # a_r of (4.7), Table 4.1's a_v
  rolling_b_s2_per_m2: 5.18e-7   # b_r of (4.7), Table 4.1's b_v
  rolling_resistance: body       # (4.7) on the body, as (4.9) and (5.6) take it | wheels: a moment at each wheel (docs/torque.md)
  front_diff_efficiency: 1.0     # eta of the differentials while driving; 1 in (4.2), (5.1)-(5.3)
  rear_diff_efficiency: 1.0
  gear_ratios: [4.70, 2.99, 2.15, 1.77, 1.52, 1.28, 1.00, 0.85]  # assumed 8-speed automatic

tires:
  undeformed_radius_front_m: 0.407   # assumed: 275/65R18
  undeformed_radius_rear_m: 0.407    # assumed
  lumped_param: 507.94               # t_p of (4.16), Table 4.1
  stiffness_a_front: 4.5e-4          # a_i of (4.16), Table 4.1
  stiffness_b_front: 3.45            # b_i of (4.16), Table 4.1
  stiffness_a_rear: 4.5e-4
  stiffness_b_rear: 3.45
  stiffness_unit_n_per_m: 9806.65    # (4.16) read in kgf/mm: see docs/equations.md
  nominal_pressure_front_kpa: 240    # assumed; used while no pressure frame is valid
  nominal_pressure_rear_kpa: 240
  longitudinal_stiffness_front_n: 2.5e5  # C_f, Table 4.1
  longitudinal_stiffness_rear_n: 2.5e5   # C_r, Table 4.1
  relaxation_length_front_m: 0.0     # sigma of the transient slip (R.1), docs/equations.md;
  relaxation_length_rear_m: 0.0      # 0: the text's (4.4); CTM-1/2/3 and the speed take it
  # speed_stiffness_front_n / _rear_n: a pair of the speed (4.10)-(4.11)'s own; absent, the speed
  # takes the pair above (tcestd calibrate fits it: docs/torque.md "The speed pair")

actuator:
  motor_inertia_kgm2: 7.0e-5         # J_m, Table 3.1
  motor_damping_nms: 1.17e-3         # b_1, Table 3.1
  motor_resistance_ohm: 0.25         # R, Table 3.1
  motor_inductance_h: 0.495e-3       # L, Table 3.1
  torque_constant_nm_per_a: 0.036    # K_t, Table 3.1 (labels swapped in the text)
  back_emf_v_s_per_rad: 0.036        # K_e, Table 3.1
  supply_voltage_v: 12.0             # assumed
  reduction_ratio: 50                # i_r, assumed
  reduction_efficiency: 0.9          # eta_r, assumed
  lever_ratio: 1.0                   # i_s, assumed
  lever_efficiency: 0.9              # eta_s, assumed
  ramp_efficiency: 0.95              # eta_p, assumed
  cam_slope_m_per_rad: 0.01          # k_cam of (2.6), assumed
  cam_intercept_m: 0.0               # b_cam, assumed
  ball_ramp_gain: 0.25               # k_br of (2.7), assumed
  ball_ramp_offset_m: -0.40e-3       # b_br: the pack's coordinate, from the drawing (tcsim's plant)
  cam_poly_m: [0.0, 0.016, -0.006917, 0.002315]  # g(theta_2) of (3.3) [m, m/rad, m/rad^2, m/rad^3]: the cam's
                                     # measured profile (Fig. 2.4); replaces k_cam, b_cam (docs/touchpoint.md)
  operating_cam_rad: 0.6795          # tangent of (2.16): median bench angle (tcestd calibrate-actuator)
  lever_follows_cam: false           # true: the force at the ball reaches the motor through the cam's local slope (docs/touchpoint.md "The lever follows the cam"); false: the constant c_f of (2.15)
  ball_orbit_radius_m: 0.05          # r_b, assumed
  ramp_angle_deg: 5.0                # beta, assumed
  clutch_stiffness_n_per_m: 2.0e7    # k_c, assumed
  clutch_spring_progression_per_m: 0.0  # k_c2 of F_N = k_c e (1 + k_c2 e), e = x_b - x_ct; 0: (2.11)
  clutch_spring_knee_m: 0.0          # e_k of the pack's soft first contact (docs/touchpoint.md "The physical touchpoint"); 0: (2.11)
  nominal_touchpoint_m: 1.5e-3       # x_c0, assumed
  load_stiffness_nm_per_rad: 0.0398   # K at operating_cam_rad (tcestd calibrate-actuator on actuator-bench seeds 11, 12; docs/touchpoint.md); (2.15) gives 0.114
  cam_sensor_offset_v: 0.5           # assumed
  cam_sensor_gain_v_per_rad: 3.0     # assumed: x_c0 reads 2.30 V

estimators:
  vehicle_speed:
    min_tire_speed_mps: 0.2
    wheel_speed_lag_s: 0.0           # the ABS speeds' delay; the published speed is predicted over it
  clutch_state:
    slip_threshold_rpm: 5.0          # Delta_0 of (4.21)
    hysteresis_rpm: 1.0              # assumed
    open_below_cam_v: 2.30           # the nominal touchpoint in cam-sensor volts: open below it until x_ct converges
    open_follows_touchpoint: true    # then open below the estimated x_ct_v less open_margin_v
    open_margin_v: 0.02              # ~3 SD of a converged x_ct (5 um) at 0.82 mm/V
  ctm1:                              # the torque equation (4.2)/(4.26) shared by CTM-1/2/3
    min_speed_mps: 1.0
    accel_filter_tau_s: 0.04         # first-order filter on the w_f difference (docs/torque.md)
  torque:
    model: ekf_ui                    # ekf_ui (Ch. 5, the default) | ctm1 | ctm2 | ctm3 (Ch. 4)
    ekf_min_speed_mps: 1.0           # the EKF-UI runs above this estimated speed
  acceleration_phase:                # "accelerating" of (4.18) and the EKF-UI window (docs/torque.md)
    on_mps2: 0.15                    # low-passed a_x above this starts a phase
    off_mps2: 0.05                   # below this (or brake on) ends it
    filter_tau_s: 0.05
  radius_compensation:               # CTM-2 (4.18)-(4.19): dr = n1 a_x^2 + n2 a_x + n3, free in sign
    n_f1_s4_per_m: 3.0e-4            # (4.27)
    n_f2_s2: 0.0
    n_f3_m: 0.0
    n_r1_s4_per_m: 0.0               # (4.31)
    n_r2_s2: 0.0
    n_r3_m: 0.0
  slip_compensation:                 # CTM-3 (4.22)-(4.23) as (5.10)
    slip_speed_factor: 0.5           # the text's 1/2, unexplained (docs/torque.md)
    blend_time_s: 0.1                # overtaken <-> slip ramp, so T_f does not jump
  ekf_ui:                            # Ch. 5; W, V, P_0 as standard deviations per step
    input_model: unknown_input       # unknown_input (5.26)-(5.31) | random_walk (T_f a state, docs/torque.md)
    process_sd_t_f_nm: 20.0          # random_walk: T_f change per step (N m)
    initial_sd_t_f_nm: 500.0         # random_walk: T_f prior at a (re)start (N m)
    sd_model_error_rel: 0.0          # published sigma: sqrt(var + (this * T_f)^2), tools/tune-ekf-noise
    process_sd_w_f_radps: 1.0        # W = diag[1, 1, 10] of 5.5.1
    process_sd_w_r_radps: 1.0
    process_sd_v_mps: 3.1623
    meas_sd_w_f_radps: 1.0e-3        # V = diag[1e-6, 1e-6] of 5.5.1
    meas_sd_v_mps: 1.0e-3
    initial_sd_w_f_radps: 1.0        # P_xp,0 = diag[1, 1, 1] of 5.5.1
    initial_sd_w_r_radps: 1.0
    initial_sd_v_mps: 1.0
    initial_torque_nm: 0.0           # u_1(0) of 5.5.1
    init_from_measurement: true      # x_0 from the measurement, not 0.01 (docs/torque.md)
    floor_wheel_radps: 0.5           # states kept off the zeros of (A.1)'s denominators
    floor_speed_mps: 0.1
    innovation_gate_sd: 5.0          # speed innovation gate
    max_consecutive_rejections: 10   # then re-initialise on the measurement
    max_gap_s: 0.1
  touchpoint:                        # Ch. 2-3, docs/touchpoint.md
    scheme: adaptive                 # adaptive (Ch. 2) | backstepping (Ch. 3) | direct (1.2.2) | off
    touchpoint_min_m: 1.0e-3         # projection bounds of theta (2.24); assumed
    touchpoint_max_m: 2.5e-3
    # initial_touchpoint_m: 1.5e-3   # start value; default actuator.nominal_touchpoint_m
    velocity_filter_tau_s: 0.05      # low-pass of the ball velocity from the cam signal
    friction:                        # ball-ramp friction, 2.5
      model: mgkf                    # none | coulomb (2.30) | gkf (2.32) | mgkf (2.33)
      coulomb_n: 20                  # F_c = coulomb_n + coulomb_per_load * F_N; assumed
      coulomb_per_load: 0.01
      stiction_n: 30                 # F_s = stiction_n + stiction_per_load * F_N; assumed
      stiction_per_load: 0.015
      efficiency_share: 0.0          # share of stiction_per_load kept at speed (the efficiency, docs/touchpoint.md (T.3)); 0: (2.32)
      viscous_n_s_per_m: 2000        # F_v; assumed
      stribeck_velocity_mps: 1.0e-3  # v_s; assumed
      stribeck_exponent: 2           # delta
      static_velocity_mps: 2.0e-5    # v_0 of (2.33): below the slow release's ball speeds
                                     # (docs/touchpoint.md); the text's 5e-4 makes every sample static
    trigger:                         # Table 2.1: every condition must hold
      mode: table                    # table: the rows as written; release_slip: the ball moving back (docs/touchpoint.md)
      min_vehicle_speed_mps: 0.2     # v > v_0: rolling (launches engage at standstill)
      motor_voltage_min_v: -12.0     # u in [u_0, u_max]; the text's u_max is 0
      motor_voltage_max_v: 12.0      # the text's 0 fits a release by reversed voltage; a controller
                                     # holding against the spring releases with u > 0 (docs/touchpoint.md)
      ball_velocity_min_mps: -1.0e-3 # v_b in [v_b0, v_b_max]; the text's v_b_max is 0; faster is a release (2.5.3)
      ball_velocity_max_mps: 0.0
      ball_beyond_nominal_m: 0.0     # x_p > x_c0 + this
      max_steering_angle_deg: 10     # C_v < w_0
      slip_min_rpm: -5               # Delta_l < Delta rpm < Delta_u; -Delta_0 of (4.21): overtaken or slipping
      slip_max_rpm: 300
      min_dwell_s: 0.05              # added: all of the above this long first
      min_release_speed_mps: 2.0e-5  # release_slip: v_b <= -this (the ball moving back, not still)
      ball_beyond_estimate_m: 0.0    # release_slip: x_p > x_ct_hat + this (the current estimate)
    adaptive:                        # normalized gradient (2.23)-(2.24)
      gamma: 0.05                    # Gamma in (0, 2)
      tau_rad2_per_nm2: 1.0          # tau of m^2 = tau + phi^2
      min_regressor_rad_per_nm: 1.0  # no update while |phi| is smaller
      converged_sd_m: 5.0e-6         # health: converged when SD(x_ct) is below
      settle_tau_s: 0.0              # settling filter of y' (2.22), s; 0: the text's (docs/touchpoint.md)
      min_samples: 50
    backstepping:                    # normalized least squares (3.13)-(3.14)
      kappa_rad2: 0.04
      initial_covariance_nm2: 1.0    # P(0)
      forgetting: 0.99               # lambda; 1 is the text's (3.14); memory 1/(1-lambda) = 100 updates (docs/touchpoint.md)
      converged_sd_m: 2.0e-5         # the identified K makes d per metre of x_ct 4x smaller than (2.15)'s
      min_samples: 50
      reference_filter_tau_s: 0.05   # 3.4.1, control mode
      control: false                 # true: bench/HIL control mode, TCESTD_COMMAND at outputs.command_id (docs/touchpoint.md)
      # command_limit_v: 12          # |u| limit of the command; default actuator.supply_voltage_v
    direct:                          # production direct detection, baseline
      window_m: 0.3e-3               # search x_c0 +- window; below the open pre-position gap
      baseline_tau_s: 0.2            # slip baseline filter below the window
      slip_drop_rpm: 1.0             # |slip - baseline| that marks torque onset or end; assumed
      min_ball_velocity_mps: 1.0e-4
      min_vehicle_speed_mps: 2.0
      detection_lag_s: 0.0
      average_gain: 0.3              # EWMA across engagements
  friction:                          # Ch. 6, docs/friction.md
    surfaces: 12                     # n_c of (6.1); assumed (tcsim's plant)
    inner_radius_m: 0.054            # R_ci of (6.2); assumed
    outer_radius_m: 0.070            # R_co of (6.2); assumed
    min_normal_force_n: 300          # (6.3) only above this F_N ...
    min_slip_rpm: 1.0                # ... and while the clutch slips
    min_mu: 0.01                     # plausibility window of (6.3)
    max_mu: 0.5
    fuse: true                       # T_f and n_c mu F_N R_ceff combined by their variances
    normal_force_sd_floor_n: 50      # added to k_c SD(x_ct) in the table torque's SD
    fusion:                          # (F.1)-(F.2), docs/friction.md "Fused torque"
      min_slip_rpm: 1.0              # the table torque is a measurement while |slip| >= this (and F_N >= min_normal_force_n)
      initial_bias_sd_nm: 200        # table torque bias SD b before any disagreement with T_f
      min_bias_sd_nm: 5              # floor of b
      bias_time_constant_samples: 2000  # EW window of the mean square T_f - table disagreement (F.2)
      shared_error_rel: 0.2          # (F.3) shared error SD / |T|: chosen on launches-8, the calibration drive's tire-law floor is 20-21 % (docs/friction.md)
    table:                           # RLS table (6.4)-(6.12), Thomas solve
      nodes_rpm: [0, 5, 10, 15]      # the text's axis; up to 64 nodes
      initial_value: 0.11            # Theta(0), the prior at every node
      forgetting: 0.999              # beta of (6.10), per learned sample
      initial_information: 1.0       # R(0) = this I
      floor_information: 1.0         # lambda_0 of (6.10'): R stays >= lambda_0 I
      initial_residual_sd: 0.01
      residual_time_constant_samples: 500

outputs:
  interface: can0
  base_id: 0x6A0                     # 0x6A0 torque, 0x6A1 speed, 0x6A2 clutch, 0x6A3 health, 0x6A4 bus, 0x6A5 friction
  extended: false
  # command_id: 0x6A6               # TCESTD_COMMAND in control mode; default base_id + 6

# `tcestd run` only (docs/live.md): real-time scheduling and memory locking, when the unit's
# LimitRTPRIO=/LimitMEMLOCK= allow them; bus-off restart when systemd-networkd does not.
# live:
#   lock_memory: true
#   realtime_priority: 40
#   restart_bus_off: false
#   state_save_period_s: 60           # learned state saved this often, after each engagement, on stop
