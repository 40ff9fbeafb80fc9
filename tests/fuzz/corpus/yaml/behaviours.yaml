intention:
  behaviours:
    x: opposite
    "x[0]": opposite
    coinciding: coinciding
safety:
  force_limit: 100
  release_force: 2
