name: cruise-2wd
description: "2WD cruise with the clutch open: accelerate in 2WD, hold 25 m/s, a gentle hill."
initial: {speed_mps: 15, gear: 4}
segments:
  - {duration_s: 15, speed_mps: 25, clutch: open}
  - {duration_s: 20, speed_mps: 25, clutch: open, grade_pct: 3}
  - {duration_s: 15, speed_mps: 25, clutch: open}
