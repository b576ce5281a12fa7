# The fault sequence of the back-end benchmark (the paper's Table 1 causes of tracking failure,
# made on purpose), for any world: `tenax simulate --faults examples/faults_table3.yaml --seconds 300`.
faults:
  - {type: blackout, at: 40, duration: 1.0}        # camera covered / power glitch
  - {type: spin, at: 80, duration: 1.2, rate: 3.0} # fast in-place rotation (motion blur, no overlap)
  - {type: textureless, at: 120, duration: 2.5, residual: 0.03}  # drives up to a blank wall
  - {type: kidnap, at: 160, to: spawn}             # carried back to the start
  - {type: exposure, at: 200, duration: 2.0, gain: 0.08}  # lights off for two seconds
  - {type: spin, at: 240, duration: 1.2, rate: -3.0}
