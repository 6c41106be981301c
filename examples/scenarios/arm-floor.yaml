# The two-link arm of literature.md (planar_arm: l = 0.5 m, m = 1 kg, uniform links, g = 9.81,
# theta1 from the horizontal, theta2 relative) hammering the floor with its tip every 0.5 s.
# The reference is generated: impacts at q* with v- = (-2, 0) rad/s, v+ from
# Newton's law with e = 0.7, quintic flights in between, u_ff by inverse dynamics. The plant
# starts 2 cm and 10 mrad off and is tracked by the computed-torque PD (poles at -10, -10).
name: arm-floor
model:
  type: planar_arm
  restitution: 0.7
reference:
  q_impact: [0.6, -1.2]     # l1 sin(0.6) + l2 sin(-0.6) = 0: the tip on the floor
  v_pre: [-2.0, 0.0]
  period: 0.5
  source: analytic
x0:
  q: [0.62, -1.21]
gains:
  kp: 100
  kd: 20
t_end: 4.8
# The laws compared: the computed-torque PD, law (12) and the mirror law through the
# impact map linearised at the reference's impact configuration.
controllers: [pd, dissipative, ideal]
