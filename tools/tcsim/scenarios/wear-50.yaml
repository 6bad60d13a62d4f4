name: wear-50
description: "60 launches with a slipping clutch and slow wear (2 um per engagement): touchpoint statistics (Table 2.2), mu table convergence (Fig. 6.7)."
initial: {speed_mps: 0, gear: 1}
plant: {wear_per_engagement_um: 2.0}
repeat: 60
segments:
  - {duration_s: 1.5, brake: 0.4, clutch: open}
  - {duration_s: 6, pedal: 0.4, clutch: 350}
  - {duration_s: 3, pedal: 0.55, clutch: 500}
  - {duration_s: 3, pedal: 0.1, clutch: open}
  - {duration_s: 10, speed_mps: 0, accel_mps2: 3, clutch: open, until_speed_below_mps: 0.05}
