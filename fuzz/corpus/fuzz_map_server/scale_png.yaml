image: map.png
mode: scale
resolution: 0.1
origin: [-1.5, 2.25, 0.0]
negate: true
occupied_thresh: 0.9
free_thresh: 0.1
