name: x
bodies: []
