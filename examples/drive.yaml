# A scripted drive for `tenax simulate --drive examples/drive.yaml`: segments of constant
# forward speed v (m/s) and yaw rate w (rad/s), played in order; the robot stops after the last.
segments:
  - {v: 0.2, w: 0.0, seconds: 4}
  - {v: 0.1, w: 0.5, seconds: 3}
  - {v: 0.2, w: 0.0, seconds: 3}
  - {v: 0.0, w: -0.8, seconds: 2}
