# Finding 2 (experiment): wider tubes (fixed d = 4 mm) give a weaker reverse
# effect. Step mass scaled with D^2 (0.036, 0.050, 0.223 kg); lab geometry;
# 3 realizations.
sweep:
  experiment: ../lab/reference.yaml
  axes:
    - {key: tube.diameter, values: [0.044, 0.052, 0.105]}
    - {key: protocol.step_mass, values: [0.036, 0.050, 0.223]}
  combine: zip
  realizations: 3
  seed: 1
