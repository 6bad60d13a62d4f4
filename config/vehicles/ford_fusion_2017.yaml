# tcestd configuration: 2017 Ford Fusion (front-wheel drive, no transfer case), for the public
# candump logs in ../shared/data/real/ford_fusion_2017 (autti/abraham, MIT).
#
# The car has no transfer-case clutch: it tests what the clutch estimators stand on. "Front"
# is the driven axle, so T_f is the front axle's torque at the differential input and
# i_fd * T_f is comparable with the car's own total wheel torque PrplWhlTot2_Tq_Actl.
# Parameters marked "public" come from published specifications; "calibrated" ones were
# fitted by `tcestd calibrate` (see docs/real-vehicles.md); "assumed" ones are neither.

dbc: ../../../shared/data/real/dbc/ford_lincoln_base_pt.dbc   # used in place, not copied

can:
  interfaces: [can0]

tick:
  period_ms: 10

inputs:
  wheel_speed_fl: {message: WheelSpeed, signal: WhlFl_W_Meas}     # rad/s, 100 Hz
  wheel_speed_fr: {message: WheelSpeed, signal: WhlFr_W_Meas}
  wheel_speed_rl: {message: WheelSpeed, signal: WhlRl_W_Meas}
  wheel_speed_rr: {message: WheelSpeed, signal: WhlRr_W_Meas}
  accel_x: {message: Accel_Data_FD1, signal: VehLong2_A_Actl, period_ms: 10}   # no cycle time in the DBC; 100 Hz in the logs
  # Transmission input torque; the car reports no torque ratio on this bus, so T_to (and
  # T_r) stay invalid and say so in their status bit.
  engine_torque: {message: VehicleOperatingModes, signal: TrnAin_Tq_Actl}
  torque_ratio: absent
  gear: absent
  motor_voltage: absent
  cam_position: absent
  motor_brake: absent
  tire_pressure_front: absent
  tire_pressure_rear: absent
  brake_switch: absent           # BpedDrvAppl_D_Actl is an enumeration (1 not braking, 2 braking)
  steering_angle: absent
  yaw_rate: absent

vehicle:
  name: ford-fusion-2017
  mass_kg: 1680                  # public: curb mass 1,605 kg (2.5 L S) + driver 75 kg
  cg_to_front_axle_m: 1.11       # public: wheelbase 2.850 m; 61 % front weight (assumed)
  cg_to_rear_axle_m: 1.74
  front_diff_ratio: 3.07         # assumed (6F35 final drive)
  rear_diff_ratio: 3.07          # undriven axle: only used for the slip speed
  front_inertia_kgm2: 1.8        # assumed: two wheels, half shafts, differential
  drag_product_kg_per_m: 0.76    # public: C_d 0.275, 2.3 m^2, 1.2 kg/m^3
  rolling_a: 0.012               # assumed
  rolling_b_s2_per_m2: 5.0e-7    # assumed

tires:
  # public: 235/50R17 (SE standard fitment) is 0.333 m unloaded. Calibrated: rolling radii
  # 0.32449 m front, 0.32526 m rear (tcestd calibrate on the 30->80 km/h run, with
  # Veh_V_ActlBrk; docs/real-vehicles.md), written as the undeformed radius of (4.12).
  undeformed_radius_front_m: 0.328527
  undeformed_radius_rear_m: 0.327836
  lumped_param: 360.6            # t_p of (4.16) for 235/50R17 (AR 50, S_N 235 mm, D_R 431.8 mm)
  stiffness_a_front: 4.5e-4      # Table 4.1's tire coefficients (assumed alike)
  stiffness_b_front: 3.45
  stiffness_a_rear: 4.5e-4
  stiffness_b_rear: 3.45
  stiffness_unit_n_per_m: 9806.65
  nominal_pressure_front_kpa: 240   # public: door-placard 35 psi
  nominal_pressure_rear_kpa: 240
  # calibrated jointly with the (4.19) coefficients below against PrplWhlTot2_Tq_Actl
  # (30->80 km/h run); fitted alone it would be 419,376 N with a 179 N*m residual.
  longitudinal_stiffness_front_n: 31194.6
  longitudinal_stiffness_rear_n: 2.5e5    # Table 4.1: the undriven axle does not identify it

estimators:
  torque:
    model: ctm2                  # the tire-force torque of the driven axle; the EKF-UI needs T_to
  radius_compensation:           # (4.19), calibrated on the 30->80 km/h run
    n_f1_s4_per_m: 0.00278135
    n_f2_s2: -0.0188242
    n_f3_m: -0.00159994
    n_r1_s4_per_m: -9.33795e-05
    n_r2_s2: -0.00095855
    n_r3_m: 0.000116821
  clutch_state:
    slip_threshold_rpm: 5.0
    hysteresis_rpm: 1.0
    open_below_cam_v: 0.0        # no actuator: never "open" by cam

outputs:
  interface: can0
  base_id: 0x6A0                 # unused by the car's bus log
