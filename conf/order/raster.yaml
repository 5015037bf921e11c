# Row-major order (paper Sec. 3.3, Fig. 4c).
name: raster
seed: 0
