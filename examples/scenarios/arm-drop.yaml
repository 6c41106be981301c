# The two-link arm of arm-floor.yaml alone, no reference and no law (u = 0): released at rest
# with its tip 0.2 m above the floor, it falls, bounces with e = 0.7, its impacts accumulate and
# it comes to rest on the floor in persistent contact (then it pivots about the tip until it
# lifts off or the horizon ends). Run: hytrack simulate examples/scenarios/arm-drop.yaml
name: arm-drop
model:
  type: planar_arm
  restitution: 0.7
reference: none
x0:
  q: [0.9, -1.2]   # tip at l1 sin(0.9) + l2 sin(-0.3) = 0.244 m
t_end: 3
