# raw mode, 16-bit PGM
image: "map16.pgm"
mode: raw
resolution: 1
origin: [0, 0, 0]
occupied_thresh: 0.65
free_thresh: 0.25
