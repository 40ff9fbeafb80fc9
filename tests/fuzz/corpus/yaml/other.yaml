sim:
  anything: [1, 2]
ros:
  rate: 100
learn: {}
