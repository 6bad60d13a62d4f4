name: actuator-bench
description: "Calibration bench: vehicle at rest on the brakes, clutch torque requests stepped up and down (actuator step responses), for identifying the load stiffness K (tcestd calibrate-actuator, docs/touchpoint.md)."
initial: {speed_mps: 0, gear: 1}
repeat: 10
segments:
  - {duration_s: 1.5, brake: 1.0, clutch: open}
  - {duration_s: 1.5, brake: 1.0, clutch: 150}
  - {duration_s: 1.5, brake: 1.0, clutch: 300}
  - {duration_s: 1.5, brake: 1.0, clutch: 500}
  - {duration_s: 1.5, brake: 1.0, clutch: 700}
  - {duration_s: 1.5, brake: 1.0, clutch: 900}
  - {duration_s: 1.5, brake: 1.0, clutch: 1200}
  - {duration_s: 1.5, brake: 1.0, clutch: 800}
  - {duration_s: 1.5, brake: 1.0, clutch: 400}
  - {duration_s: 1.5, brake: 1.0, clutch: 200}
  - {duration_s: 1.5, brake: 1.0, clutch: open}
