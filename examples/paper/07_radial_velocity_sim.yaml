# Finding 7 (simulation): a random radial release velocity of 0.1 m/s strongly
# weakens the effect.
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - {key: protocol.radial_velocity, values: [0.0, 0.1]}
  realizations: 3
  seed: 1
