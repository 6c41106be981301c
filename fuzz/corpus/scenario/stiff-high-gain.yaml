# High-gain tracking of the bouncing ball: k_p = 10^6, k_d = 2·10^3 (a critically damped error
# pole pair at −1000 /s). The closed loop is stiff — the error decays on a millisecond scale while
# the reference evolves on seconds — so the BDF method needs far fewer steps than Adams.
# `hytrack simulate stiff-high-gain.yaml` uses bdf; override with --set or edit `method` to compare.
name: stiff-high-gain
reference:
  source: analytic        # the closed form (15): CVODE integrates the stiff plant only
x0: [2, 10]
t_end: 10
solver:
  method: bdf
  rtol: 1.0e-8
  atol: 1.0e-8
  output_dt: 0.01
gains:
  kp: 1.0e6
  kd: 2.0e3
  P: synthesize
controllers: [dissipative]
