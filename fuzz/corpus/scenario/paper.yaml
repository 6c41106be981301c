# The bouncing ball of Section V of the paper, every key written out. Identical to the scenario
# `hytrack compare` runs when no --scenario is given (an empty file gives the same).
name: paper
description: Bouncing ball, feedforward (14), reference (15), law (12) against PD and the ideal law.

bouncing_ball:          # the parameters of the built-in pieces of Section V
  gravity: 10           # G [m/s^2]
  restitution: 0.5      # ε of the reference (15)
  launch_speed: 5       # v [m/s]

plant:
  restitution: 0.5      # ε of (1b), in (0, 1]
  force:                # f(t, x) of (1a): gravity
    type: standard
    constant: -10

reference:
  source: integrated    # integrated with the plant as in (6), or analytic (the closed form)
  closed_form: bouncing_ball   # (15): used for `analytic`, for `check` and for the figures
  feedforward:
    type: bouncing_ball        # (14)
  r0: [0, 5]            # r(0, 0) = (0, v)

x0: [2, 10]             # x(0, 0)
t0: 0
t_end: 30

solver:
  method: adams
  rtol: 1.0e-10
  atol: 1.0e-10
  output_dt: 0.01

gains:                  # shared by every controller unless a controller overrides them
  kp: 0.2
  kd: 0.4
  P: [[1.25, 1.25], [1.25, 3.75]]
  restitution: 0.5      # the controllers' ε (the "ideal" law always uses 1)

controllers: [pd, ideal, dissipative]

evaluation:
  P: [[1.25, 1.25], [1.25, 3.75]]   # the P of Theorem 2's V used to evaluate every law
