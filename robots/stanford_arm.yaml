# Stanford arm (Scheinman), 6 DOF with a prismatic third joint, standard D-H.
#
# Kinematics: Stanford AIM-177, figure 2.3; dynamics: R. P. Paul, "Robot Manipulators:
# Mathematics, Programming and Control", 1981, tables 6.5 and 6.6; both as given in P. Corke's
# Robotics Toolbox model (mdl_stanford / Stanford.py), SI units. Joint 3 slides along z2 with
# its fixed angle theta = -90 deg; q3 is its extension (0.305 to 1.27 m in the toolbox).
#
# One change to the published data, and why: link 5's published inertia (0.003, 0.0004, 0)
# breaks the triangle inequality (0.003 > 0.0004 + 0), so no rigid body has it and this
# format refuses it. We raise its I_zz to 0.0026, the smallest value that makes it physical.
# Everything else is as published, including centres of mass whose size (1.054 m, 6.447 m)
# suggests the source mixed units: we do not second-guess values that are possible.
# Armature (motor) inertias and gear ratios of the toolbox model are not part of the format.
name: stanford_arm
description: Stanford arm, standard D-H, prismatic joint 3 (Paul 1981 via Corke's toolbox)
convention: standard
units:
  angle: deg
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
