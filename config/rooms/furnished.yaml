# A 5 m x 4 m living room with a sofa along one wall, a table and a cabinet.
name: furnished
walls: [[0, 0], [5, 0], [5, 4], [0, 4]]
obstacles:
  - [[0.3, 3.1], [2.5, 3.1], [2.5, 3.8], [0.3, 3.8]]   # sofa
  - [[2.0, 1.2], [3.2, 1.2], [3.2, 2.0], [2.0, 2.0]]   # table
  - [[4.3, 0.2], [4.8, 0.2], [4.8, 1.4], [4.3, 1.4]]   # cabinet
start: [1.0, 1.0, 0.5]
