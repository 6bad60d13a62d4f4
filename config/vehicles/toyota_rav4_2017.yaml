# tcestd configuration: Toyota RAV4 (comma2k19 segment 40, can0), for the public log in
# ../shared/data/real/toyota_rav4_comma2k19 (commaai/comma2k19, MIT).
#
# No transfer-case clutch and no actuator: it tests wheel-speed-based vehicle speed and the
# rolling radius. Several DBC files together, as opendbc combines them; the reference DBC
# adds the engine torque. The car reports wheel speeds as linear speeds (km/h at its ABS
# module's own radius): `speed_radius_m` turns them back into rad/s. It is set to the
# effective radius the tire model gives (0.35818 m), so the speed (4.11) reads the ABS
# module's own wheel speed; the car's SPEED signal reads 2.1 % above that (a speedometer
# offset, recovered by tcestd calibrate; docs/real-vehicles.md), so it is not used to set it.
# "public" = published specifications; "assumed" = neither public nor fitted.

dbc:
  - ../../../shared/data/real/dbc/_toyota_2017.dbc
  - ../../../shared/data/real/dbc/_toyota_adas_standard.dbc
  - ../../../shared/data/real/dbc/toyota_new_mc_pt.dbc
  - ../../../shared/data/real/dbc/toyota_2017_ref_pt.dbc

can:
  interfaces: [can0]

tick:
  period_ms: 10

inputs:
  # No cycle times in these DBCs: periods as measured in the log (about 83 Hz, 41 Hz, 31 Hz).
  wheel_speed_fl: {dbc: ../../../shared/data/real/dbc/_toyota_2017.dbc, message: WHEEL_SPEEDS, signal: WHEEL_SPEED_FL, period_ms: 12, speed_radius_m: 0.35818}
  wheel_speed_fr: {dbc: ../../../shared/data/real/dbc/_toyota_2017.dbc, message: WHEEL_SPEEDS, signal: WHEEL_SPEED_FR, period_ms: 12, speed_radius_m: 0.35818}
  wheel_speed_rl: {dbc: ../../../shared/data/real/dbc/_toyota_2017.dbc, message: WHEEL_SPEEDS, signal: WHEEL_SPEED_RL, period_ms: 12, speed_radius_m: 0.35818}
  wheel_speed_rr: {dbc: ../../../shared/data/real/dbc/_toyota_2017.dbc, message: WHEEL_SPEEDS, signal: WHEEL_SPEED_RR, period_ms: 12, speed_radius_m: 0.35818}
  accel_x: {dbc: ../../../shared/data/real/dbc/_toyota_2017.dbc, message: VSC1S29, signal: DVS0PCS, period_ms: 24}
  engine_torque: {message: ENG1S01, signal: ETQREAL, period_ms: 32}
  torque_ratio: absent
  gear: absent
  motor_voltage: absent
  cam_position: absent
  motor_brake: absent
  tire_pressure_front: absent
  tire_pressure_rear: absent
  brake_switch: absent
  steering_angle: absent
  yaw_rate: absent

# Toyota's checksum (opendbc's toyota_checksum): (id + length + bytes before it) & 0xFF in
# the last byte. Every frame of these three in the log checks (tests/can/test_integrity.cpp).
integrity:
  - {dbc: ../../../shared/data/real/dbc/_toyota_2017.dbc, message: VSC1S29,
     checksum: {algorithm: sum, signal: SM228, include_id: true, include_length: true}}
  - {message: ENG1S01,
     checksum: {algorithm: sum, signal: ENG01SUM, include_id: true, include_length: true}}
  - {dbc: ../../../shared/data/real/dbc/_toyota_2017.dbc, message: SPEED,
     checksum: {algorithm: sum, signal: CHECKSUM, include_id: true, include_length: true}}

vehicle:
  name: toyota-rav4-2017
  mass_kg: 1735                  # public: curb mass 1,660 kg (AWD) + driver 75 kg
  cg_to_front_axle_m: 1.12       # public: wheelbase 2.660 m; 58 % front weight (assumed)
  cg_to_rear_axle_m: 1.54
  front_diff_ratio: 3.56         # assumed
  rear_diff_ratio: 3.56
  front_inertia_kgm2: 1.8        # assumed
  drag_product_kg_per_m: 1.14    # public: C_d 0.33, 2.87 m^2, 1.2 kg/m^3
  rolling_a: 0.012               # assumed
  rolling_b_s2_per_m2: 5.0e-7    # assumed

tires:
  undeformed_radius_front_m: 0.3622   # public: 225/65R17 (standard fitment)
  undeformed_radius_rear_m: 0.3622
  lumped_param: 354.2            # t_p of (4.16) for 225/65R17 (AR 65, S_N 225 mm, D_R 431.8 mm)
  stiffness_a_front: 4.5e-4      # Table 4.1's tire coefficients (assumed alike)
  stiffness_b_front: 3.45
  stiffness_a_rear: 4.5e-4
  stiffness_b_rear: 3.45
  stiffness_unit_n_per_m: 9806.65
  nominal_pressure_front_kpa: 240   # public: placard 35 psi
  nominal_pressure_rear_kpa: 240
  longitudinal_stiffness_front_n: 1.5e5   # assumed
  longitudinal_stiffness_rear_n: 1.5e5

estimators:
  torque:
    model: ctm2                  # no transmission output torque on this bus for the EKF-UI
  clutch_state:
    slip_threshold_rpm: 5.0
    hysteresis_rpm: 1.0
    open_below_cam_v: 0.0

outputs:
  interface: can0
  base_id: 0x6A0
