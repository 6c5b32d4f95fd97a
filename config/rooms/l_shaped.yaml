# An L-shaped room: a 6 m x 2 m leg and a 2 m x 4 m leg.
name: l_shaped
walls: [[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]]
obstacles: []
start: [1.0, 1.0, 0.0]
