# Reach into a car trunk over the sill (a box obstacle) with the right hand.
name: car_trunk_reach
human: {sex: male, percentile: 50}
free: [spine, right_arm]
targets:
  - {point: right_palm, position: [0.55, -0.20, 0.85]}
path:
  via: {right_palm: [[0.45, -0.25, 1.05]]}
obstacles:
  - {type: box, center: [0.80, 0.0, 0.35], size: [0.4, 1.4, 0.7]}
measures: {discomfort: 1.0}
duration: 1.2
time_steps: 21
