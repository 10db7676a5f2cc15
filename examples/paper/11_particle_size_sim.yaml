# Finding 11 (simulation), fixed D/d = 13: smaller particles give a larger peak
# at larger h/d. The mass per filling stays 0.050 kg, as the paper keeps it (the
# energy the falling grains deliver per filling is then the same), so the
# narrower tubes fill the 30 cm column in fewer steps (4 and 9). The fixed-D half of the
# finding (D = 52 mm, d = 2, 3, 4 mm) is 11_particle_size_fixed_d_sim.yaml.
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - {key: tube.diameter, values: [0.026, 0.039, 0.052]}
    - {key: particles.diameter, values: [0.002, 0.003, 0.004]}
    - {key: protocol.steps, values: [4, 9, 10]}
  combine: zip
  realizations: 3
  seed: 1
