# arm-floor.yaml with the arm read from ../urdf/two_link_arm.urdf (urdfdom) and its dynamics from
# Orocos KDL: the same run as the built-in planar_arm (test NDofCommand.UrdfArmRunsAsTheBuiltInArm).
name: urdf-two-link
model:
  type: urdf
  file: ../urdf/two_link_arm.urdf
  tip_link: tool
  axis: z
  offset: 0.0
  restitution: 0.7
reference:
  q_impact: [0.6, -1.2]
  v_pre: [-2.0, 0.0]
  period: 0.5
x0:
  q: [0.62, -1.21]
t_end: 4.8
