# The Franka Panda of robots/franka_panda.yaml with a tool frame (format 1.2): the hand's TCP,
# 0.107 m (the flange) + 0.1034 m (the hand) along z of {7}, turned -45 degrees about it as
# Franka's hand is. For the kinematics tests.
name: franka_panda_tcp
description: Franka Emika Panda with its hand TCP as the tool frame
convention: modified
tool:                            # the TCP in {7}
  origin: [0, 0, 0.2104]
  rpy: [0, 0, -0.7853981633974483]
joints:
  - name: panda_joint1
    type: revolute
    alpha: 0
    a: 0
    d: 0.333
    theta: 0
    link:
      mass: 4.970684
      com: [3.875e-03, 2.081e-03, 0]
      inertia: {xx: 7.0337e-01, xy: -1.3900e-04, xz: 6.7720e-03, yy: 7.0661e-01, yz: 1.9169e-02, zz: 9.1170e-03}
  - name: panda_joint2
    type: revolute
    alpha: -1.5707963267948966
    a: 0
    d: 0
    theta: 0
    link:
      mass: 0.646926
      com: [-3.141e-03, -2.872e-02, 3.495e-03]
      inertia: {xx: 7.9620e-03, xy: -3.9250e-03, xz: 1.0254e-02, yy: 2.8110e-02, yz: 7.0400e-04, zz: 2.5995e-02}
  - name: panda_joint3
    type: revolute
    alpha: 1.5707963267948966
    a: 0
    d: 0.316
    theta: 0
    link:
      mass: 3.228604
      com: [2.7518e-02, 3.9252e-02, -6.6502e-02]
      inertia: {xx: 3.7242e-02, xy: -4.7610e-03, xz: -1.1396e-02, yy: 3.6155e-02, yz: -1.2805e-02, zz: 1.0830e-02}
  - name: panda_joint4
    type: revolute
    alpha: 1.5707963267948966
    a: 0.0825
    d: 0
    theta: 0
    link:
      mass: 3.587895
      com: [-5.317e-02, 1.04419e-01, 2.7454e-02]
      inertia: {xx: 2.5853e-02, xy: 7.7960e-03, xz: -1.3320e-03, yy: 1.9552e-02, yz: 8.6410e-03, zz: 2.8323e-02}
  - name: panda_joint5
    type: revolute
    alpha: -1.5707963267948966
    a: -0.0825
    d: 0.384
    theta: 0
    link:
      mass: 1.225946
      com: [-1.1953e-02, 4.1065e-02, -3.8437e-02]
      inertia: {xx: 3.5549e-02, xy: -2.1170e-03, xz: -4.0370e-03, yy: 2.9474e-02, yz: 2.2900e-04, zz: 8.6270e-03}
  - name: panda_joint6
    type: revolute
    alpha: 1.5707963267948966
    a: 0
    d: 0
    theta: 0
    link:
      mass: 1.666555
      com: [6.0149e-02, -1.4117e-02, -1.0517e-02]
      inertia: {xx: 1.9640e-03, xy: 1.0900e-04, xz: -1.1580e-03, yy: 4.3540e-03, yz: 3.4100e-04, zz: 5.4330e-03}
  - name: panda_joint7
    type: revolute
    alpha: 1.5707963267948966
    a: 0.088
    d: 0
    theta: 0
    link:
      mass: 7.35522e-01
      com: [1.0517e-02, -4.252e-03, 6.1597e-02]
      inertia: {xx: 1.2516e-02, xy: -4.2800e-04, xz: -1.1960e-03, yy: 1.0027e-02, yz: -7.4100e-04, zz: 4.8150e-03}
