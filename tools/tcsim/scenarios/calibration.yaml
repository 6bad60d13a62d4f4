name: calibration
description: "Calibration drive for tcestd calibrate (not an evaluation drive): 2WD cruises at three speeds and coasting for the rolling radii, launches locked and slipping at four pedal levels and a rolling acceleration for the tire stiffness, inertia and T_to scale. Log the torque sensor and GNSS reference."
initial: {speed_mps: 0, gear: 1}
segments:
  - {duration_s: 2, brake: 0.4, clutch: open}
  - {duration_s: 1, brake: 0.4, clutch: lock}
  - {duration_s: 7, pedal: 0.35, clutch: lock}
  - {duration_s: 12, speed_mps: 12, clutch: open}
  - {duration_s: 6, pedal: 0.65, clutch: lock}
  - {duration_s: 12, speed_mps: 25, clutch: open}
  - {duration_s: 8, pedal: 0, clutch: open}
  - {duration_s: 10, speed_mps: 0, accel_mps2: 2.5, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 1.5, brake: 0.4, clutch: open}
  - {duration_s: 1, brake: 0.4, clutch: 250}
  - {duration_s: 8, pedal: 0.4, clutch: 250}
  - {duration_s: 10, speed_mps: 18, clutch: open}
  - {duration_s: 5, pedal: 0.85, clutch: lock}
  - {duration_s: 10, speed_mps: 8, accel_mps2: 2.0, clutch: open}
  - {duration_s: 8, pedal: 0.55, clutch: 450}
  - {duration_s: 12, speed_mps: 0, accel_mps2: 3.0, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 1.5, brake: 0.4, clutch: open}
  - {duration_s: 1, brake: 0.4, clutch: lock}
  - {duration_s: 9, pedal: 0.95, clutch: lock}
  - {duration_s: 15, speed_mps: 0, accel_mps2: 3.0, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 1, brake: 0.4, clutch: open}
