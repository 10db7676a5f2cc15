# The lab's particle sizes (Fig. 2b): d = 2, 3 and 4 mm glass beads in the
# D = 52 mm tube, lab geometry (60 cm tube filled from its top), 0.050 kg per
# step for every size; 3 realizations. The 2 mm beads are 8x as many grains
# at a smaller time step: that point is most of the cost.
sweep:
  experiment: ../lab/reference.yaml
  axes:
    - {key: particles.diameter, values: [0.002, 0.003, 0.004]}
  realizations: 3
  seed: 1
