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

vehicle:
  name: example-4wd-pickup
  mass_kg: 2949                  # Table 4.1
  cg_to_front_axle_m: 1.60       # assumed
  cg_to_rear_axle_m: 1.95        # assumed (wheelbase 3.55 m)
  front_diff_ratio: 3.09         # i_fd, Table 4.1
  rear_diff_ratio: 3.09          # i_rd, Table 4.1
  front_inertia_kgm2: 1.6        # J_f, Table 4.1
  drag_product_kg_per_m: 0.7965  # C_a rho_a A_a, Table 4.1
  rolling_a: 0.0136              # a_r of (4.7), Table 4.1's a_v
  rolling_b_s2_per_m2: 5.18e-7   # b_r of (4.7), Table 4.1's b_v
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
  ball_ramp_offset_m: 0.0            # b_br, assumed
  ball_orbit_radius_m: 0.05          # r_b, assumed
  ramp_angle_deg: 5.0                # beta, assumed
  clutch_stiffness_n_per_m: 2.0e7    # k_c, assumed
  nominal_touchpoint_m: 1.5e-3       # x_c0, assumed
  cam_sensor_offset_v: 0.5           # assumed
  cam_sensor_gain_v_per_rad: 3.0     # assumed: x_c0 reads 2.30 V

estimators:
  vehicle_speed:
    min_tire_speed_mps: 0.2
  clutch_state:
    slip_threshold_rpm: 5.0          # Delta_0 of (4.21)
    hysteresis_rpm: 1.0              # assumed
    open_below_cam_v: 2.30           # the nominal touchpoint in cam-sensor volts
  ctm1:
    min_speed_mps: 1.0
    accel_filter_tau_s: 0.04

outputs:
  interface: can0
  base_id: 0x6A0                     # 0x6A0 torque, 0x6A1 speed, 0x6A2 clutch, 0x6A3 health, 0x6A4 bus
  extended: false

# `tcestd run` only (docs/live.md): real-time scheduling and memory locking, when the unit's
# LimitRTPRIO=/LimitMEMLOCK= allow them; bus-off restart when systemd-networkd does not.
# live:
#   lock_memory: true
#   realtime_priority: 40
#   restart_bus_off: false
