# The Stanford arm of robots/stanford_arm.yaml (standard D-H, a prismatic joint) with a tool
# frame turned about all three axes (format 1.2), in the file's units (m, deg). For the
# kinematics tests.
name: stanford_arm_tool
description: Stanford arm with an oblique tool frame
convention: standard
units:
  angle: deg
tool:
  origin: [0.05, -0.02, 0.15]
  rpy: [10, -20, 30]
joints:
  - type: revolute
    alpha: -90
    a: 0
    d: 0.412
    theta: 0
    link:
      mass: 9.29
      com: [0, 0.0175, -0.1105]
      inertia: {xx: 0.276, yy: 0.255, zz: 0.071}
  - type: revolute
    alpha: 90
    a: 0
    d: 0.154
    theta: 0
    link:
      mass: 5.01
      com: [0, -1.054, 0]
      inertia: {xx: 0.108, yy: 0.018, zz: 0.100}
  - type: prismatic
    alpha: 0
    a: 0.0203
    d: 0
    theta: -90
    link:
      mass: 4.25
      com: [0, 0, -6.447]
      inertia: {xx: 2.51, yy: 2.51, zz: 0.006}
  - type: revolute
    alpha: -90
    a: 0
    d: 0
    theta: 0
    link:
      mass: 1.08
      com: [0, 0.092, -0.054]
      inertia: {xx: 0.002, yy: 0.001, zz: 0.001}
  - type: revolute
    alpha: 90
    a: 0
    d: 0
    theta: 0
    link:
      mass: 0.630
      com: [0, 0.566, 0.003]
      inertia: {xx: 0.003, yy: 0.0004, zz: 0.0026}
  - type: revolute
    alpha: 0
    a: 0
    d: 0
    theta: 0
    link:
      mass: 0.51
      com: [0, 0, 1.554]
      inertia: {xx: 0.013, yy: 0.013, zz: 0.0003}
