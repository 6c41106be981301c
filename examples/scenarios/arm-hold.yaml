# The two-link arm held at q_d = (0.8, -1.0) rad by a joint PD with gravity compensation, written
# as an expression law for the plant alone (no reference): u = M(q)(−K_p (q − q_d) − K_d v) + h,
# so that the joint error obeys ë + 20 ė + 100 e = 0 exactly (critically damped, poles at −10).
# Run: hytrack simulate examples/scenarios/arm-hold.yaml
name: arm-hold
model:
  type: planar_arm
  restitution: 0.7
reference: none
x0:
  q: [0.6, -0.8]
t_end: 2
constants: {q1d: 0.8, q2d: -1.0, k: 100, c: 20}
controllers:
  - name: hold
    type: expression
    control:
      - "M1_1*(-k*(q1 - q1d) - c*v1) + M1_2*(-k*(q2 - q2d) - c*v2) + h1"
      - "M2_1*(-k*(q1 - q1d) - c*v1) + M2_2*(-k*(q2 - q2d) - c*v2) + h2"
