name: standing-start-locked
description: "Standing start with the clutch locked (overtaken): brisk launch in 4WD, cruise, stop."
initial: {speed_mps: 0, gear: 1}
segments:
  - {duration_s: 2, brake: 0.4, clutch: open}
  - {duration_s: 1.5, brake: 0.4, clutch: lock}
  - {duration_s: 10, pedal: 0.7, clutch: lock}
  - {duration_s: 6, speed_mps: 22, clutch: lock}
  - {duration_s: 12, speed_mps: 0, accel_mps2: 2.5, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 1, brake: 0.4, clutch: open}
