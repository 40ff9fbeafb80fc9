a: &v [1, 2, 3]
admittance:
  mass: *v
