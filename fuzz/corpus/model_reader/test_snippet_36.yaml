drivers:
  - {name: d, type: coordinate, body: a, coordinate: z, position: 0}
