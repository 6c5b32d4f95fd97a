# The paper's Table 1 (Vilisov, "Learning mobile robot based on adaptive controlled
# Markov chains"). P[k][i][j]: probability that the next bump is in state j after
# decision k in state i; R[k][i][j]: that step's payoff (useful path travelled).
description: Paper Table 1, two bumpers and two reactions
states: [left_bumper, right_bumper]
decisions: [back_turn_left, back_turn_right]
P:
  - [[0.05, 0.95], [0.19, 0.81]]   # back_turn_left
  - [[0.27, 0.73], [0.48, 0.52]]   # back_turn_right
R:
  - [[45, 79], [44, 31]]
  - [[25, 23], [93, 45]]
start: [0.5, 0.5]
