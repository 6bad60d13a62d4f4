name: shifts-under-load
description: "Full-pedal launch through four upshifts with the clutch locked, then a kick-down."
initial: {speed_mps: 0, gear: 1}
segments:
  - {duration_s: 1.5, brake: 0.4, clutch: lock}
  - {duration_s: 14, pedal: 0.9, clutch: lock, until_speed_above_mps: 27}
  - {duration_s: 6, pedal: 0.25, clutch: lock}
  - {duration_s: 5, pedal: 1.0, clutch: lock}
  - {duration_s: 4, pedal: 0.0, clutch: open}
