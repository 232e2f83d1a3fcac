# random_robot_1: a seeded random robot, written by validation/make_random_robots.py.
name: random_robot_1
convention: standard
units: {length: m, angle: rad, inertia: kg*m^2}
gravity: [-13.227437254898, -9.346254708324, 3.040414565157]
sensor:
  origin: [-0.259451056209, 0.212069262776, 0.034180464459]
  rpy: [-2.341396424185, 2.638688227108, -2.286220369855]
joints:
  - type: revolute
    alpha: -1.112482521336
    a: -0.436213422945
    d: -0.475028821125
    theta: 0.479800960877
    link:
      mass: 6.521987978396
      com: [-0.264423178764, 0.177870671586, -0.145319014033]
      inertia: {xx: 0.074694743265, yy: 0.071119322648, zz: 0.051512605762, xy: 0.021428673655, xz: 0.003727791441, yz: 0.003951327493}
