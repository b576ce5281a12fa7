# A fault schedule for `tenax simulate --faults examples/faults.yaml` (times in simulated seconds).
faults:
  - {type: blackout, at: 20.0, duration: 1.0}            # black frames
  - {type: blur, at: 30, duration: 0.5, strength: 15}    # Gaussian blur, kernel ~15 px
  - {type: exposure, at: 40, duration: 2, gain: 0.3}     # under-exposure
  - {type: drop, at: 50, duration: 0.5}                  # frames not delivered
  - {type: kidnap, at: 60, x: 1.0, y: -1.0, yaw: 1.57}   # robot carried to (1, -1), facing +y (must be free: not in corridor)
