name: low-mu
description: "Snow (mu 0.3): launches in 2WD and 4WD locked with tire slip beyond the linear range, braking."
initial: {speed_mps: 0, gear: 1}
road: {mu: 0.3}
segments:
  - {duration_s: 1.5, brake: 0.3, clutch: open}
  - {duration_s: 5, pedal: 0.45, clutch: open}
  - {duration_s: 3, pedal: 0.0, clutch: open}
  - {duration_s: 8, brake: 0.15, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 1.5, brake: 0.3, clutch: lock}
  - {duration_s: 6, pedal: 0.7, clutch: lock}
  - {duration_s: 4, speed_mps: 8, clutch: lock}
  - {duration_s: 8, brake: 0.25, clutch: open, until_speed_below_mps: 0.05}
  - {duration_s: 1, brake: 0.3, clutch: open}
