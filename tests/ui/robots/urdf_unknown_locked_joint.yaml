# Format 1.1: a robot file that refers to a URDF, with a misspelt locked joint.
urdf: two_link.urdf
locked:
  sholder: 0
