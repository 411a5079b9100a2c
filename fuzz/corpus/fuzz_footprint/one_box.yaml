name: box
wheels:
  - {x: 0, y: 0, length: 0.5, width: 0.25}
