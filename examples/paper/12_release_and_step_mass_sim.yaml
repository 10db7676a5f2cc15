# Finding 12 (simulation): neither the size of the release region nor the
# amount per pour changes the effect appreciably (a null result: compare the
# points' means in standard errors).
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - {key: hopper.release_radius, values: [0.0, 0.015]}
    - {key: protocol.step_mass, values: [0.025, 0.050, 0.075]}
  realizations: 3
  seed: 1
