# Converted by `dh convert` from the URDF validation/urdf/ur_description/ur5_robot.urdf (dh-dynamics 0.1.0).
# The chain from `world` to `tool0`; each D-H link is one rigid body of these URDF links:
#   base: world, base_link, base
#   joint 1 `shoulder_pan_joint`: shoulder_link
#   joint 2 `shoulder_lift_joint`: upper_arm_link
#   joint 3 `elbow_joint`: forearm_link
#   joint 4 `wrist_1_joint`: wrist_1_link
#   joint 5 `wrist_2_joint`: wrist_2_link
#   joint 6 `wrist_3_joint`: wrist_3_link, tool0, ee_link
# The joint variables are the URDF's joint positions. {S} is the root link's frame; the tip link's frame in {N} (where payloads are given): origin [0.0, 0.0, 0.0], rotation rows [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].
# Written by dh-model (robot_file::to_yaml).
name: "ur5_converted"
description: "converted from the URDF `validation/urdf/ur_description/ur5_robot.urdf` (robot `ur5`), chain from `world` to `tool0`"
convention: modified
units: {length: m, angle: deg, inertia: kg*m^2}
gravity: [0.0, 0.0, -9.80665]
sensor:
  origin: [0.0, 0.0, 0.0]
  rpy: [0.0, 0.0, 0.0]
base:
  mass: 4.0
  com: [0.0, 0.0, 0.0]
  inertia: {xx: 0.00443333156, yy: 0.00443333156, zz: 0.0072, xy: 0.0, xz: 0.0, yz: 0.0}
joints:
  - name: "shoulder_pan_joint"
    type: revolute
    alpha: 0.0
    a: 0.0
    d: 0.089159
    theta: 0.0
    link:
      mass: 3.7
      com: [0.0, 0.0, 0.0]
      inertia: {xx: 0.010267495893, yy: 0.010267495893, zz: 0.00666, xy: 0.0, xz: 0.0, yz: 0.0}
    limits: {position: [-360.000000000024, 360.000000000024], velocity: 180.4817054662093}
  - name: "shoulder_lift_joint"
    type: revolute
    alpha: 270.0
    a: 0.0
    d: 0.0
    theta: 0.0
    link:
      mass: 8.393
      com: [0.28, 0.0, 0.13585]
      inertia: {xx: 0.0151074, yy: 0.22689067591, zz: 0.22689067591, xy: 0.0, xz: 0.0, yz: 0.0}
    limits: {position: [-360.000000000024, 360.000000000024], velocity: 180.4817054662093}
  - name: "elbow_joint"
    type: revolute
    alpha: 0.0
    a: 0.425
    d: 0.0
    theta: 0.0
    link:
      mass: 2.275
      com: [0.25, 0.0, 0.016149999999999998]
      inertia: {xx: 0.004095, yy: 0.049443313556, zz: 0.049443313556, xy: 0.0, xz: 0.0, yz: 0.0}
    limits: {position: [-180.000000000012, 180.000000000012], velocity: 180.4817054662093}
  - name: "wrist_1_joint"
    type: revolute
    alpha: 0.0
    a: 0.39225000000000004
    d: 0.10915
    theta: 0.0
    link:
      mass: 1.219
      com: [0.0, 0.0, -0.093]
      inertia: {xx: 0.111172755531, yy: 0.21942, zz: 0.111172755531, xy: 0.0, xz: 0.0, yz: 0.0}
    limits: {position: [-360.000000000024, 360.000000000024], velocity: 183.3464944418635}
  - name: "wrist_2_joint"
    type: revolute
    alpha: 270.0
    a: 0.0
    d: 0.09465
    theta: 0.0
    link:
      mass: 1.219
      com: [0.0, 0.0, -0.09465]
      inertia: {xx: 0.111172755531, yy: 0.111172755531, zz: 0.21942, xy: 0.0, xz: 0.0, yz: 0.0}
    limits: {position: [-360.000000000024, 360.000000000024], velocity: 183.3464944418635}
  - name: "wrist_3_joint"
    type: revolute
    alpha: 90.0
    a: 0.0
    d: 0.08230000000000001
    theta: 180.0
    link:
      mass: 0.1879
      com: [0.0, 0.0, -0.08230000000000001]
      inertia: {xx: 0.0171364731454, yy: 0.033822, zz: 0.0171364731454, xy: 0.0, xz: 0.0, yz: 0.0}
    limits: {position: [-360.000000000024, 360.000000000024], velocity: 183.3464944418635}
