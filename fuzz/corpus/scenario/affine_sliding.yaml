x0: [1, -1]
solver: {method: affine}
controllers: [dissipative]
