reference:
  feedforward: {type: expression, expression: "mod(piece, 2) == 1 ? 7.5 : 0", breakpoints: [0, 2], period: 3}
  r0: [0, 5]
