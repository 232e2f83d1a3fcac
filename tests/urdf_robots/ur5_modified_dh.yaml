# Universal Robots UR5, written by hand as a modified D-H table (Craig) for issue 13's
# "same speed" check: the D-H parameters are UR's published ones (d1 89.159, a2 425,
# a3 392.25, d4 109.15, d5 94.65, d6 82.3 mm) with the frame signs of the URDF's joint
# axes, so that q is the URDF's joint position; the masses, centres of mass and inertias are
# the ones of example-robot-data's ur5_robot.urdf, re-expressed in these frames by hand
# (quarter turns: entries permuted, signs flipped). Its dynamics match Pinocchio's reading of
# that URDF (tests/urdf.rs).
name: ur5_hand_written
description: UR5, modified D-H written by hand, inertias of example-robot-data's URDF
convention: modified
units: {length: mm, angle: deg}
base:
  mass: 4.0
  com: [0, 0, 0]
  inertia: {xx: 0.00443333156, yy: 0.00443333156, zz: 0.0072}
joints:
  - name: shoulder_pan
    type: revolute
    alpha: 0
    a: 0
    d: 89.159
    theta: 0
    link:
      mass: 3.7
      com: [0, 0, 0]
      inertia: {xx: 0.010267495893, yy: 0.010267495893, zz: 0.00666}
  - name: shoulder_lift
    type: revolute
    alpha: -90
    a: 0
    d: 0
    theta: 0
    link:
      mass: 8.393
      com: [280, 0, 135.85]
      inertia: {xx: 0.0151074, yy: 0.22689067591, zz: 0.22689067591}
  - name: elbow
    type: revolute
    alpha: 0
    a: 425
    d: 0
    theta: 0
    link:
      mass: 2.275
      com: [250, 0, 16.15]
      inertia: {xx: 0.004095, yy: 0.049443313556, zz: 0.049443313556}
  - name: wrist_1
    type: revolute
    alpha: 0
    a: 392.25
    d: 109.15
    theta: 0
    link:
      mass: 1.219
      com: [0, 0, -93]
      inertia: {xx: 0.111172755531, yy: 0.21942, zz: 0.111172755531}
  - name: wrist_2
    type: revolute
    alpha: -90
    a: 0
    d: 94.65
    theta: 0
    link:
      mass: 1.219
      com: [0, 0, -94.65]
      inertia: {xx: 0.111172755531, yy: 0.111172755531, zz: 0.21942}
  - name: wrist_3
    type: revolute
    alpha: 90
    a: 0
    d: 82.3
    theta: 180
    link:
      mass: 0.1879
      com: [0, 0, -82.3]
      inertia: {xx: 0.0171364731454, yy: 0.033822, zz: 0.0171364731454}
