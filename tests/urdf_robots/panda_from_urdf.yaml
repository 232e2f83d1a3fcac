# The Franka Panda of example-robot-data's URDF, with its hand: the two finger joints branch
# off the hand, so this robot file (format 1.1) locks them closed and names the tip.
urdf: ../../validation/urdf/panda_description/panda.urdf
name: panda_from_urdf
tip: panda_hand
locked:
  panda_finger_joint1: 0
  panda_finger_joint2: 0
# A capsule on link 3, in its URDF frame (tests/urdf.rs checks where it lands in {S}).
capsules:
  panda_link3: {from: [0, 0, -0.1], to: [0, 0, 0.05], radius: 0.06}
