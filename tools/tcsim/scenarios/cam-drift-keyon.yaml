name: cam-drift-keyon
description: "A drive that starts with the cam sensor 0.12 V high (it drifted since the last drive): the controller's end-stop learn at key-on, then four slipping launches; the home-stop check flags it (docs/touchpoint.md, Cam sensor drift)."
initial: {speed_mps: 0, gear: 1}
sensors: {cam_drift_v: 0.12, cam_drift_start_s: 0, cam_drift_ramp_s: 0.001}
plant: {home_at_start: true}
repeat: 4
segments:
  - {duration_s: 1.5, brake: 0.4, clutch: open}
  - {duration_s: 8, pedal: 0.45, clutch: 400}
  - {duration_s: 3, pedal: 0.1, clutch: open}
  - {duration_s: 10, speed_mps: 0, accel_mps2: 3, clutch: open, until_speed_below_mps: 0.05}
