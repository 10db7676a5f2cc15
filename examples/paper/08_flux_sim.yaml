# Finding 8 (simulation): a lower flux (the same mass over a longer pour)
# weakens the effect.
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - {key: protocol.flux, values: [0.01, 0.005]}
  realizations: 3
  seed: 1
