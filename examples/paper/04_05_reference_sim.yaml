# Findings 4 and 5 (simulation): the reference case in the paper's simulated
# 30 cm column, released from its top. Expected: the experiment's pattern with
# a larger peak (4); per layer (fig6_layers.png of each job), a positive force
# near the free surface that shrinks for higher layers (5). 3 realizations.
sweep:
  experiment: ../simulation/reference.yaml
  realizations: 3
  seed: 1
