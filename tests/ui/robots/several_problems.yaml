name: bad_robot
convention: modified
units: {length: furlong}
joints:
  - type: revolute
    alpha: 0
    a: 0
    d: 0.3
    theta: 0
    link:
      mass: -1.0
      com: [0, 0, 0.1]
      inertia: {xx: 0.1, yy: 0.1, zz: 0.05}
  - type: hinge
    alpha: 0
    a: 0.5
    theta: 0
    link:
      mass: 1.0
      com: [0, 0, 0.1, 4]
      inertia: {xx: 0.1, yy: 0.1, zz: 0.05}
      colour: red
