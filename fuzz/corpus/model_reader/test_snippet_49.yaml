bodies: &x
  - *x
