# The pouring height (the paper's finding 6): the reference case released from
# three heights above the base, 2 realizations each, 3 filling steps.
sweep:
  experiment: ../simulation/reference.yaml
  set: {protocol.steps: 3}
  axes:
    - {key: protocol.release_height, values: [0.30, 0.165, 0.085]}
  realizations: 2
  seed: 1
