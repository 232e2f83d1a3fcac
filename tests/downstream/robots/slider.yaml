# A vertical slider carrying 5 kg: joint force = m (g + qdd).
name: slider
convention: modified
gravity: [0, 0, -9.81]
base:
  mass: 10
  com: [0.1, 0, -0.05]
  inertia: {xx: 0.1, yy: 0.1, zz: 0.1}
joints:
  - type: prismatic
    alpha: 0
    a: 0
    d: 0.2
    theta: 0
    link:
      mass: 5.0
      com: [0, 0, 0]
      inertia: {xx: 0.01, yy: 0.01, zz: 0.01}
