# `tenax simulate --config examples/simulate.yaml --out DIR`: every key is optional, unknown keys
# are an error, and command-line flags override what is set here.
world: default
seconds: 30
seed: 3
lighting: day
camera:
  width: 640
  height: 480
  fps: 15
  height_m: 0.35
  pitch_deg: 17
  fovy_deg: 60
robot:
  wheel_separation_m: 0.23
  wheel_radius_m: 0.035
timestep_s: 0.002
