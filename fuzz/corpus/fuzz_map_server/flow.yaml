{image: map.pgm, resolution: 2.5e-2, origin: [1e3, -4, -0.0], occupied_thresh: 1, free_thresh: 0, negate: False}
