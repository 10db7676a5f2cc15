# Finding 2 in the simulated 30 cm column (Fig. 12a): tube diameters D = 44,
# 52 and 105 mm at fixed d = 4 mm, released from the column's top. The step
# mass scales with D^2 (0.036, 0.050, 0.223 kg), so every tube gains the same
# fill height per step. D = 105 mm holds 4x the grains and dominates the cost.
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - {key: tube.diameter, values: [0.044, 0.052, 0.105]}
    - {key: protocol.step_mass, values: [0.036, 0.050, 0.223]}
  combine: zip
  realizations: 3
  seed: 1
