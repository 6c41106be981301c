# A unit mass resting on a stop under gravity G = 10 (the paper's plant (1), no reference), pushed
# up with u = 15 on t in [2, 2.4) and left alone otherwise. It stays in contact until the push
# starts, lifts off at t = 2 (the contact force 10 − 15 turns negative), leaves the push at
# q = 0.4 m, v = 2 m/s and lands at t = 2.4 + (2 + sqrt(12))/10 = 2.946 s, then bounces with
# e = 1/2 until its impacts accumulate and it rests again.
# Run: hytrack simulate examples/scenarios/mass-push.yaml
name: mass-push
plant:
  force: {type: standard, constant: -10}
  restitution: 0.5
reference: none
x0: [0, 0]
t_end: 6
controllers:
  - name: push
    type: expression
    breakpoints: [2, 2.4]
    control: "t >= 2 && t < 2.4 ? 15 : 0"
