name: cam-drift-long
description: "As cam-drift, but 24 launches and the 0.12 V drift starting at 240 s, after the touchpoint estimators have converged (Fig. 2.23; tools/touchpoint-report)."
initial: {speed_mps: 0, gear: 1}
sensors: {cam_drift_v: 0.12, cam_drift_start_s: 240, cam_drift_ramp_s: 120}
repeat: 24
segments:
  - {duration_s: 1.5, brake: 0.4, clutch: open}
  - {duration_s: 8, pedal: 0.45, clutch: 400}
  - {duration_s: 3, pedal: 0.1, clutch: open}
  - {duration_s: 10, speed_mps: 0, accel_mps2: 3, clutch: open, until_speed_below_mps: 0.05}
