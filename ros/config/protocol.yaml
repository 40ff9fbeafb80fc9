# A guided recording session: each class of Table 1 toward a candidate target of targets.candidates
# (config/default.yaml), the targets alternating sides so every path is long, and changes of intention
# part way that the operator marks (~record/mark_change). A step ends after its duration or when the
# robot reaches the target. docs/ROS.md, "Record your operators, train, deploy".
protocol:
  version: 1
  max_velocity: 0.1   # the robot's own speed while recording [m/s]: paths last their steps
  steps:
    - {class: coinciding, target: 1, duration: 6}
    - {class: accompany, target: 2, duration: 6}
    - {class: opposite, target: 1, duration: 6}
    - {class: coinciding_deviation, target: 3, duration: 6}
    - {class: coinciding, target: 0, duration: 6}
    - {class: opposite, target: 3, duration: 8, change: {to: coinciding, after: 4}}
    - {class: accompany, target: 0, duration: 8, change: {to: coinciding_deviation, after: 4}}
    - {class: coinciding, target: 3, duration: 8, change: {to: opposite, after: 4}}
    - {class: coinciding_deviation, target: 2, duration: 8, change: {to: accompany, after: 4}}
    - {class: opposite, target: 1, duration: 6}
    - {class: coinciding, target: 2, duration: 8, change: {to: coinciding_deviation, after: 4}}
    - {class: accompany, target: 1, duration: 6}
    - {class: coinciding_deviation, target: 0, duration: 8, change: {to: opposite, after: 4}}
    - {class: coinciding, target: 3, duration: 6}
    - {class: opposite, target: 2, duration: 8, change: {to: accompany, after: 4}}
    - {class: accompany, target: 3, duration: 8, change: {to: coinciding, after: 4}}
