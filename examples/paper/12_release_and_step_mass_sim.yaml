# Finding 12 (simulation): neither the size of the release region nor the
# amount per pour changes the effect appreciably (a null result: compare the
# points' means in standard errors). Every point loads the same 0.5 kg, so
# each step mass reaches the same h/d (about 40): 20 steps of 0.025 kg, 10 of
# 0.050 kg, 7 of 0.075 kg.
sweep:
  experiment: ../simulation/reference.yaml
  set: {protocol.loaded_mass: 0.5}
  axes:
    - {key: hopper.release_radius, values: [0.0, 0.015]}
    - {key: protocol.step_mass, values: [0.025, 0.050, 0.075]}
  realizations: 3
  seed: 1
