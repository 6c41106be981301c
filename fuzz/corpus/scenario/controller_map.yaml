controllers:
  - {name: dissipative, kp: 1, P: synthesize, Q: [[1, 0], [0, 1]]}
