# The paper's example written with expressions instead of built-ins: gravity as a constant,
# the feedforward (14) as a piecewise expression with its periodic breakpoints. The reference is
# integrated (no closed form is declared, so r(0, 0) is given).
name: paper-expressions
constants:
  G: 10
  eps: 0.5
plant:
  restitution: 0.5
  force: "-G"
reference:
  feedforward:
    type: expression
    # (14): (1 − ε²)G on the rising part of each period, 0 after the apex. The breakpoints 0, 2,
    # 3, 5, 6, … (v/(Gε²) = 2, period (v/(εG))(1 + 1/ε) = 3) number the pieces 1, 2, 3, …: the
    # rising parts are the odd pieces (piece 0 would be before t = 0).
    expression: "mod(piece, 2) == 1 ? (1 - eps^2)*G : 0"
    breakpoints: [0, 2]
    period: 3
  r0: [0, 5]
x0: [2, 10]
t_end: 30
controllers: [dissipative]
