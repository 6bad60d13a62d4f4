name: cam-drift
description: "Repeated slipping launches while the cam position sensor drifts by 0.12 V (Fig. 2.23)."
initial: {speed_mps: 0, gear: 1}
sensors: {cam_drift_v: 0.12, cam_drift_start_s: 60, cam_drift_ramp_s: 120}
repeat: 12
segments:
  - {duration_s: 1.5, brake: 0.4, clutch: open}
  - {duration_s: 8, pedal: 0.45, clutch: 400}
  - {duration_s: 3, pedal: 0.1, clutch: open}
  - {duration_s: 10, speed_mps: 0, accel_mps2: 3, clutch: open, until_speed_below_mps: 0.05}
