# A two-mass impact oscillator (model: linear): masses 1 and 0.5 kg on springs 40 and 20 N/m
# (the second coupled to the first), light damping, gravity on both, the first mass against a
# stop at q1 = 0 (w = (1, 0)). The reference impacts the stop every 0.6 s; the computed-torque
# PD tracks it from a start 5 cm off.
name: two-mass
model:
  type: linear
  M: [[1.0, 0.0], [0.0, 0.5]]
  C: [[0.1, 0.0], [0.0, 0.05]]
  K: [[60.0, -20.0], [-20.0, 20.0]]
  force: [-9.81, -4.905]
  w: [1.0, 0.0]
  c: 0.0
  restitution: 0.6
reference:
  q_impact: [0.0, 0.2]
  v_pre: [-1.5, 0.0]
  period: 0.6
x0:
  q: [0.05, 0.25]
  v: [0.9, 0.0]
gains:
  kp: 100
  kd: 20
t_end: 4.5
# The laws compared: the computed-torque PD, law (12) and the mirror law through the
# impact map linearised at the reference's impact configuration.
controllers: [pd, dissipative, ideal]
