name: demo
description: "The default drive (about a minute): locked launch, 2WD cruise, slipping launch, shifts, braking."
initial: {speed_mps: 0, gear: 1}
segments:
  - {duration_s: 2, brake: 0.4, clutch: open}
  - {duration_s: 1, brake: 0.4, clutch: lock}
  - {duration_s: 8, pedal: 0.6, clutch: lock}
  - {duration_s: 10, speed_mps: 20, clutch: open}
  - {duration_s: 8, speed_mps: 0, accel_mps2: 3, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 1.5, brake: 0.4, clutch: open}
  - {duration_s: 9, pedal: 0.5, clutch: 350}
  - {duration_s: 10, speed_mps: 22, clutch: lock}
  - {duration_s: 5, pedal: 0.9, clutch: lock}
  - {duration_s: 12, speed_mps: 0, accel_mps2: 3.5, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 2, brake: 0.4, clutch: open}
