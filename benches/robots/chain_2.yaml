# chain_2: a seeded random robot, written by validation/make_random_robots.py.
name: chain_2
convention: modified
units: {length: m, angle: rad, inertia: kg*m^2}
gravity: [0.0, 0.0, -9.81]
sensor:
  origin: [0.149045798881, -0.203287310508, -0.173848192593]
  rpy: [2.446600761536, 0.286594865698, -2.177117474561]
joints:
  - type: revolute
    alpha: 1.570796326795
    a: 0.159485882639
    d: -0.037389751325
    theta: 0.0
    link:
      mass: 14.3008086365
      com: [-0.196419624573, -0.196411647276, -0.04020500854]
      inertia: {xx: 0.228578180774, yy: 0.233138739056, zz: 0.244312138613, xy: -2.1811978e-05, xz: -0.004833282825, yz: 0.007287881147}
  - type: revolute
    alpha: -1.570796326795
    a: -0.144440634489
    d: -0.447700214625
    theta: 0.0
    link:
      mass: 11.206643188899
      com: [0.152924457582, -0.232510591403, 0.189718995257]
      inertia: {xx: 0.146712678464, yy: 0.172258276494, zz: 0.166605992782, xy: -0.011385041131, xz: 0.008595227464, yz: -0.030578302132}
