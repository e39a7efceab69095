# Scene for the overhead-reach picture: a high shelf and the target above it.
targets:
  - point: right_index_tip
    position: [0.47, -0.14, 2.12]
obstacles:
  - type: box
    center: [0.62, -0.14, 2.00]
    size: [0.30, 0.80, 0.03]
