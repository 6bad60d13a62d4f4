name: launches-8
description: "8 launches with a slipping clutch (wear-50's cycle, 140 s): the demo's touchpoint and mu table at work, the learned state carried in a state file."
initial: {speed_mps: 0, gear: 1}
plant: {wear_per_engagement_um: 2.0}
repeat: 8
segments:
  - {duration_s: 1.5, brake: 0.4, clutch: open}
  - {duration_s: 6, pedal: 0.4, clutch: 350}
  - {duration_s: 3, pedal: 0.55, clutch: 500}
  - {duration_s: 3, pedal: 0.1, clutch: open}
  - {duration_s: 10, speed_mps: 0, accel_mps2: 3, clutch: open, until_speed_below_mps: 0.05}
