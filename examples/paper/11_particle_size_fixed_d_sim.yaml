# Finding 11 (simulation), fixed D = 52 mm: smaller d gives a slightly larger
# peak at larger h/d; in dimensional units the curves nearly collapse.
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - {key: particles.diameter, values: [0.002, 0.003, 0.004]}
  realizations: 3
  seed: 1
