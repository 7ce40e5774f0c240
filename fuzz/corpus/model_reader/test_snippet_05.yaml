name: x
joints: []
