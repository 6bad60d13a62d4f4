name: mixed-hour
description: "An hour of mixed driving: town launches (locked and slipping), highway cruise in 2WD, hills, a wet patch, braking."
initial: {speed_mps: 0, gear: 1}
repeat: 12
segments:
  - {duration_s: 3, brake: 0.4, clutch: open}
  - {duration_s: 8, pedal: 0.5, clutch: lock}
  - {duration_s: 20, speed_mps: 14, clutch: open}
  - {duration_s: 10, speed_mps: 0, accel_mps2: 2.5, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 4, brake: 0.4, clutch: open}
  - {duration_s: 9, pedal: 0.45, clutch: 300}
  - {duration_s: 25, speed_mps: 16, clutch: open}
  - {duration_s: 30, speed_mps: 16, clutch: 200, grade_pct: 5}
  - {duration_s: 20, speed_mps: 30, accel_mps2: 1.2, clutch: open}
  - {duration_s: 85, speed_mps: 30, clutch: open}
  - {duration_s: 30, speed_mps: 28, clutch: lock, mu: 0.6}
  - {duration_s: 20, speed_mps: 25, clutch: open, grade_pct: -4}
  - {duration_s: 15, speed_mps: 12, accel_mps2: 2, clutch: open}
  - {duration_s: 12, speed_mps: 0, accel_mps2: 3, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 5, brake: 0.4, clutch: open}
  - {duration_s: 7, pedal: 0.7, clutch: lock}
  - {duration_s: 10, speed_mps: 0, accel_mps2: 3, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 6, brake: 0.4, clutch: open}
