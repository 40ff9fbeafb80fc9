# A guided recording session: the classes of Table 1, each toward a candidate target of
# targets.candidates (config/default.yaml), some with a change of intention part way that the operator
# marks (~record/mark_change). Each step ends after its duration or when the robot reaches the target.
# docs/ROS.md, "Record your operators, train, deploy".
protocol:
  version: 1
  steps:
    - {class: coinciding, target: 0, duration: 5}
    - {class: accompany, target: 1, duration: 5}
    - {class: opposite, target: 0, duration: 5}
    - {class: coinciding_deviation, target: 1, duration: 5}
    - {class: coinciding, target: 3, duration: 6, change: {to: opposite, after: 3}}
    - {class: accompany, target: 2, duration: 5}
    - {class: opposite, target: 1, duration: 6, change: {to: coinciding, after: 3}}
    - {class: coinciding_deviation, target: 0, duration: 5}
    - {class: coinciding, target: 2, duration: 5, change: {to: coinciding_deviation, after: 2.5}}
    - {class: opposite, target: 3, duration: 5}
    - {class: accompany, target: 0, duration: 6, change: {to: coinciding, after: 3}}
    - {class: coinciding_deviation, target: 3, duration: 6, change: {to: opposite, after: 3}}
