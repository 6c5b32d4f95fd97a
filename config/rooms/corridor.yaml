# A long narrow corridor, 8 m x 1.2 m: turning back along it pays.
name: corridor
walls: [[0, 0], [8, 0], [8, 1.2], [0, 1.2]]
obstacles: []
start: [4.0, 0.6, 0.0]
