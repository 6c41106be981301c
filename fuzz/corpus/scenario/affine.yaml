solver:
  method: affine
t_end: 3
