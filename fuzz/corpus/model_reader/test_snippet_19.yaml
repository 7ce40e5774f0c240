forces:
  - {name: 'it''s', type: torque, body: b, torque: 2}
