# arm-floor.yaml with the arm written as text (model: expression): M(q), h(t, q, v) and the
# tip's height g_N(q) as muparser expressions of q1, q2, v1, v2; W is given and checked against
# the derivative of g_N. It runs as the built-in planar_arm (test MechanicalModels.ArmAsExpressionsIsTheBuiltInArm).
name: arm-expressions
model:
  type: expression
  n: 2
  constants: {l1: 0.5, l2: 0.5, m1: 1, m2: 1, lc1: 0.25, lc2: 0.25, I1: 0.020833333333333332, I2: 0.020833333333333332, g: 9.81}
  M:
    - ["m1*lc1^2 + I1 + m2*(l1^2 + lc2^2 + 2*l1*lc2*cos(q2)) + I2", "m2*(lc2^2 + l1*lc2*cos(q2)) + I2"]
    - ["m2*(lc2^2 + l1*lc2*cos(q2)) + I2", "m2*lc2^2 + I2"]
  h:
    - "-m2*l1*lc2*sin(q2)*(2*v1*v2 + v2^2) + (m1*lc1 + m2*l1)*g*cos(q1) + m2*lc2*g*cos(q1 + q2)"
    - "m2*l1*lc2*sin(q2)*v1^2 + m2*lc2*g*cos(q1 + q2)"
  g_N: "l1*sin(q1) + l2*sin(q1 + q2)"
  W: ["l1*cos(q1) + l2*cos(q1 + q2)", "l2*cos(q1 + q2)"]
  restitution: 0.7
reference:
  q_impact: [0.6, -1.2]
  v_pre: [-2.0, 0.0]
  period: 0.5
x0:
  q: [0.62, -1.21]
t_end: 4.8
