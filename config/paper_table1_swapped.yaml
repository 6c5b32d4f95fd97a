# The paper's Table 1 with its two decisions' rows swapped: the world after a change
# (a new floor, a moved bumper), for drift runs. Its optimum is (2,1) where Table 1's
# is (1,2). Used by `bumper-mdp demo --drift` and `base_sim drift_file`.
description: Paper Table 1 with the decisions swapped (a changed world)
states: [left_bumper, right_bumper]
decisions: [back_turn_left, back_turn_right]
P:
  - [[0.27, 0.73], [0.48, 0.52]]   # back_turn_left (Table 1's back_turn_right)
  - [[0.05, 0.95], [0.19, 0.81]]   # back_turn_right (Table 1's back_turn_left)
R:
  - [[25, 23], [93, 45]]
  - [[45, 79], [44, 31]]
start: [0.5, 0.5]
