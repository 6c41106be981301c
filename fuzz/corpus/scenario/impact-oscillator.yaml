# A harmonically forced impact oscillator: a mass on a spring and a damper, driven by
# A cos(ωt), against a rigid stop at x1 = 0 (spring rest position 0.5 m above the stop).
# The reference is the same oscillator driven by its own feedforward; the controllers must make
# the plant, started elsewhere, impact in step with it.
name: impact-oscillator
constants:
  k: 4        # stiffness [1/s^2]
  c: 0.1      # damping [1/s]
  A: 3        # forcing amplitude [m/s^2]
  w: 2.5      # forcing frequency [rad/s]
plant:
  restitution: 0.7
  force: "-k*(x1 - 0.5) - c*x2 + A*cos(w*t)"
reference:
  feedforward: "0.5*sin(w*t)"
  r0: [1, 0]
x0: [1.5, -1]
t_end: 40
solver:
  output_dt: 0.01
gains:
  kp: 1
  kd: 0.6
  P: synthesize    # AᵀP + PA = −Q with Q = I/2
controllers: [pd, dissipative]
