# A 2 kg rod turning about a vertical axis, its COM 250 mm from it: about the simplest robot.
name: some
convention: standard
units: {length: mm, angle: deg}
gravity: [0, 0, -9.81]
sensor:
  origin: [0, 0, -100]
joints:
  - name: hinge
    type: revolute
    alpha: 90          # joint axis z0 vertical; y1 of the link frame is vertical too
    a: 500
    d: 0
    theta: 0
    link:
      mass: 2.0
      com: [-250, 0, 0]
      inertia: {xx: 0, yy: 0.0416666666666667, zz: 0.0416666666666667}
