name: braking
description: "Braking from 25 m/s: moderate, then hard, to a stop; the brake switch and pitch forward."
initial: {speed_mps: 25, gear: 7}
segments:
  - {duration_s: 3, speed_mps: 25, clutch: open}
  - {duration_s: 3, brake: 0.25, clutch: open}
  - {duration_s: 4, speed_mps: 20, clutch: open}
  - {duration_s: 8, brake: 0.6, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 2, brake: 0.6, clutch: open}
