# Finding 3 (experiment): rough walls (P120, P40) about double the peak wall
# force against smooth PMMA. Rough-wall runs only to h/d < 40 (6 steps); lab
# geometry; 3 realizations. The rough walls' friction is a preset, an
# assumption (the paper did not measure it).
sweep:
  experiment: ../lab/reference.yaml
  set: {protocol.steps: 6}
  axes:
    - {key: tube.roughness, values: [smooth, P120, P40]}
  realizations: 3
  seed: 1
