name: bad_robot
convention: modified
joints:
  - type: revolute
    alpha: 0
    a: 0
    d: 0.3
    theta: 0
    link:
      mass: 0
      com: [0, 0, 0.1]
      inertia: {xx: 0.1, yy: 0.1, zz: 0.05}
