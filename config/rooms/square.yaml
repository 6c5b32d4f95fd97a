# An empty 4 m x 4 m room. Coordinates in metres, start is [x, y, heading (rad)].
name: square
walls: [[0, 0], [4, 0], [4, 4], [0, 4]]
obstacles: []
start: [2.0, 2.0, 0.0]
