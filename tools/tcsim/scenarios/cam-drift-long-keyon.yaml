name: cam-drift-long-keyon
description: "As cam-drift-long, but the 0.12 V drift is there from key-on (the drive after the sensor drifted) and the controller homes at key-on: the estimate with and without the home-stop compensation (docs/touchpoint.md, Cam sensor drift)."
initial: {speed_mps: 0, gear: 1}
sensors: {cam_drift_v: 0.12, cam_drift_start_s: 0, cam_drift_ramp_s: 0.001}
plant: {home_at_start: true}
repeat: 24
segments:
  - {duration_s: 1.5, brake: 0.4, clutch: open}
  - {duration_s: 8, pedal: 0.45, clutch: 400}
  - {duration_s: 3, pedal: 0.1, clutch: open}
  - {duration_s: 10, speed_mps: 0, accel_mps2: 3, clutch: open, until_speed_below_mps: 0.05}
