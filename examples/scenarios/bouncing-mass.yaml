# The paper's kind of example as an n-DOF scenario (n = 1): a unit mass under gravity G = 10
# above a stop at q = 0 (e = 0.5), tracking a generated reference that impacts every 1.5 s with
# v- = -10, with the paper's weak gains k_p = 0.2, k_d = 0.4. The impact-time mismatch dominates:
# the PD never converges, law (12) and the mirror law do, and both slide on their switching
# surfaces (Filippov) in many runs of a sweep over the initial state.
name: bouncing-mass
model:
  type: linear
  M: [[1.0]]
  C: [[0.0]]
  K: [[0.0]]
  force: [-10.0]
  w: [1.0]
  c: 0.0
  restitution: 0.5
reference:
  q_impact: [0.0]
  v_pre: [-10.0]
  period: 1.5
x0:
  q: [1.0]
  v: [2.0]
gains:
  kp: 0.2
  kd: 0.4
controllers: [pd, dissipative, ideal]
t_end: 30
