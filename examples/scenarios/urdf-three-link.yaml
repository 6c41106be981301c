# A three-link arm from ../urdf/three_link_arm.urdf tapping the floor with its tool every 0.5 s.
name: urdf-three-link
model:
  type: urdf
  file: ../urdf/three_link_arm.urdf
  tip_link: tool
  restitution: 0.7
reference:
  q_impact: [0.6, -1.2, 0.4868300907167957]   # the tool on the floor
  v_pre: [-2.0, 0.0, 0.0]
  period: 0.5
x0:
  q: [0.61, -1.2, 0.5]
t_end: 4.8
