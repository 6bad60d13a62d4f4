name: launch-slip
description: "Launch with the clutch slipping: a 300 N*m request, less than a locked front axle would take."
initial: {speed_mps: 0, gear: 1}
segments:
  - {duration_s: 2, brake: 0.4, clutch: open}
  - {duration_s: 1, brake: 0.4, clutch: 300}
  - {duration_s: 8, pedal: 0.45, clutch: 300}
  - {duration_s: 4, pedal: 0.0, clutch: open}
  - {duration_s: 6, brake: 0.35, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 1, brake: 0.35, clutch: open}
