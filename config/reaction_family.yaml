# A model family over the turn angle, for reaction discovery offline
# (bumper-mdp closed-loop config/reaction_family.yaml --discover). Each decision is
# a turn (turn_angles, rad, + = left); a turn between two of them is their linear
# interpolation on the circle, P and R alike. An operator shows the first two
# (+-90 degrees); turning away from the bumped side pays, turning around most.
description: A family of reactions over the turn angle, +-45, +-90 and 180 degrees
states: [left_bumper, right_bumper]
decisions: [back_turn_left, back_turn_right, turn_around, turn_left_45, turn_right_45]
turn_angles: [1.5707963267948966, -1.5707963267948966, 3.141592653589793,
              0.7853981633974483, -0.7853981633974483]
P:
  - [[0.70, 0.30], [0.45, 0.55]]   # back_turn_left
  - [[0.55, 0.45], [0.30, 0.70]]   # back_turn_right
  - [[0.50, 0.50], [0.50, 0.50]]   # turn_around
  - [[0.85, 0.15], [0.40, 0.60]]   # turn_left_45
  - [[0.60, 0.40], [0.15, 0.85]]   # turn_right_45
R:
  - [[0.3, 0.4], [1.5, 1.4]]
  - [[1.4, 1.5], [0.4, 0.3]]
  - [[2.4, 2.6], [2.6, 2.4]]
  - [[0.2, 0.2], [0.8, 0.7]]
  - [[0.7, 0.8], [0.2, 0.2]]
start: [0.5, 0.5]
