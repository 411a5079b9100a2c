# Centauro (the AVIN paper's robot): four wheel contacts at (+-0.4 m, +-0.4 m) around the base
# centre. Boxes: centre x, y [m], yaw [rad], length (along the box x axis) and width [m].
name: centauro
wheels:
  - {x: 0.4, y: 0.4, yaw: 0.0, length: 0.03, width: 0.03}
  - {x: -0.4, y: 0.4, yaw: 0.0, length: 0.03, width: 0.03}
  - {x: -0.4, y: -0.4, yaw: 0.0, length: 0.03, width: 0.03}
  - {x: 0.4, y: -0.4, yaw: 0.0, length: 0.03, width: 0.03}
