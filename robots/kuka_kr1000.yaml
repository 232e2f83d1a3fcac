# KUKA KR 1000 titan, the case study of the source article.
#
# Kinematics: Table 1 of the article, exactly as printed (modified D-H after Craig, mm, deg,
# theta_i = q_i). As printed, d2 = 1100 and d3 = 1400 lie along the joint axes z2 and z3 and
# a2 = 0, so joints 2 and 3 are coaxial; the physical robot has its 1100 mm shoulder height and
# 1400 mm upper arm elsewhere. We keep the table as printed, since the article's results
# were computed from it.
#
# Inertial data: the article takes masses, centres of mass and inertias from CAD and does not
# publish them. The values below are ours, chosen to approximate the real robot (about 4.7 t
# with its base, KUKA's data sheet gives about 4690 kg):
#   - masses split over the base and six links in the proportions of the machine's castings
#     (rotating column heaviest, wrist and flange light), summing to 4690 kg;
#   - each centre of mass on or near the segment from the link's frame origin to the next
#     frame's origin, where the link's material is;
#   - each inertia that of a homogeneous box of the size noted beside it, centred at the COM
#     and aligned with the link frame: I_xx = m (ly^2 + lz^2) / 12 and so on, which is
#     physically possible by construction. Link 1 carries a small product of inertia, as a
#     cast column would.
# The sensor sits h = 650 mm below the base frame {0}, under the robot's foot (the base link).
# Capsules (outer surfaces for contact localisation): each link's segment runs from its frame
# origin towards the next frame's origin, as the printed geometry places them, with the radius
# of the box used for its inertia.
name: kuka_kr1000_titan
description: KUKA KR 1000 titan, Table 1 of the source article; inertial data approximated (see file)
convention: modified
units:
  length: mm
  angle: deg
  inertia: kg*m^2
gravity: [0, 0, -9.80665]
sensor:
  origin: [0, 0, -650]
  rpy: [0, 0, 0]
base:                       # the foot: 1.2 x 1.2 x 0.6 m box
  mass: 1000.0
  com: [0, 0, -300]
  inertia: {xx: 150.0, yy: 150.0, zz: 240.0}
# Joint limits (format 1.1, for excitation trajectories): the range the case study's motions
# use, well inside the KR 1000 titan's axis ranges, at about 1 rad/s and 3 rad/s^2.
joints:
  - name: a1
    type: revolute
    limits: {position: [-60, 60], velocity: 57, acceleration: 170}
    alpha: 0
    a: 0
    d: 0
    theta: 0
    link:                   # rotating column: 1.1 x 1.5 x 1.0 m box
      mass: 1450.0
      com: [250, 400, 0]
      inertia: {xx: 392.7, yy: 267.0, zz: 418.1, xy: -12.5}
      capsule: {from: [0, 0, 0], to: [600, 1100, 0], radius: 450}
  - name: a2
    type: revolute
    limits: {position: [-35, 5], velocity: 57, acceleration: 170}
    alpha: -90
    a: 600
    d: 1100
    theta: 0
    link:                   # upper arm, along z2: 0.5 x 0.5 x 1.7 m box
      mass: 900.0
      com: [100, 0, 700]
      inertia: {xx: 235.5, yy: 235.5, zz: 37.5}
      capsule: {from: [0, 0, -100], to: [0, 0, 1500], radius: 300}
  - name: a3
    type: revolute
    limits: {position: [-5, 45], velocity: 57, acceleration: 170}
    alpha: 0
    a: 0
    d: 1400
    theta: 0
    link:                   # elbow housing: 0.7 x 0.8 x 0.6 m box
      mass: 700.0
      com: [50, -150, 0]
      inertia: {xx: 58.3, yy: 49.6, zz: 65.9}
      capsule: {from: [-100, 0, 0], to: [165, 0, 0], radius: 350}
  - name: a4
    type: revolute
    limits: {position: [-60, 60], velocity: 57, acceleration: 170}
    alpha: 90
    a: 65
    d: 0
    theta: 0
    link:                   # forearm, along -y4: 0.45 x 1.4 x 0.45 m box
      mass: 450.0
      com: [0, -550, 0]
      inertia: {xx: 81.1, yy: 15.2, zz: 81.1}
      capsule: {from: [0, 0, 0], to: [0, -1200, 0], radius: 250}
  - name: a5
    type: revolute
    limits: {position: [-15, 75], velocity: 57, acceleration: 170}
    alpha: 90
    a: 0
    d: 1200
    theta: 0
    link:                   # wrist: 0.35 x 0.45 x 0.35 m box
      mass: 150.0
      com: [0, 120, 0]
      inertia: {xx: 4.1, yy: 3.1, zz: 4.1}
      capsule: {from: [0, 0, 0], to: [0, 372, 0], radius: 200}
  - name: a6
    type: revolute
    limits: {position: [-90, 90], velocity: 57, acceleration: 170}
    alpha: -90
    a: 0
    d: 372
    theta: 0
    link:                   # flange: 0.3 x 0.3 x 0.1 m box
      mass: 40.0
      com: [0, 0, 50]
      inertia: {xx: 0.3, yy: 0.3, zz: 0.6}
      capsule: {from: [0, 0, 0], to: [0, 0, 150], radius: 150}
