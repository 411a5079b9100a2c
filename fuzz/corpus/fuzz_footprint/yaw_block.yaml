wheels:
  - x: 0.3
    y: -0.2
    yaw: 0.785398
    length: 0.1
    width: 0.05
  - x: -0.3
    y: 0.2
    yaw: -1.5e0
    length: 1e-1
    width: .05
