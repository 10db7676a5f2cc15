# Finding 6 (simulation): pouring from a fixed height H above the free surface;
# the peak grows with H, and H = 3.5 cm gives an effect an order of magnitude
# weaker than the reference (whose release is the column's top).
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - {key: protocol.pour_height_above_surface, values: [0.165, 0.085, 0.035]}
  realizations: 3
  seed: 1
