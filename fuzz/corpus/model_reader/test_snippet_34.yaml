drivers:
  - {name: d1, type: coordinate, body: a, coordinate: x, position: 0}
  - {name: d2, type: coordinate, body: a, coordinate: x, position: 1}
