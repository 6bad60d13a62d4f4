name: pothole
description: "Cruise at 15 m/s in 2WD and 4WD; the front-left, then the rear-right wheel drops into a pothole."
initial: {speed_mps: 15, gear: 5}
segments:
  - {duration_s: 6, speed_mps: 15, clutch: open}
  - {duration_s: 8, speed_mps: 17, clutch: lock}
events:
  - {at_s: 3.0, pothole: fl}
  - {at_s: 10.0, pothole: rr}
