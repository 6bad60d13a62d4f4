name: coast-down
description: "Coast-down in neutral from 30 m/s on a level road: drag and rolling resistance only."
initial: {speed_mps: 30, gear: 8}
segments:
  - {duration_s: 40, pedal: 0, gear: neutral, clutch: open}
