# Finding 6 (simulation, Fig. 6): pouring from a fixed height H above the free
# surface, H = 16.5, 8.5 and 3.5 cm; the peak grows with H, and H = 3.5 cm
# gives an effect an order of magnitude weaker than the reference (released
# from the column's top). bench/sweep/peak.yaml runs the reference against
# H = 3.5 cm alone.
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - {key: protocol.pour_height_above_surface, values: [0.165, 0.085, 0.035]}
  realizations: 3
  seed: 1
