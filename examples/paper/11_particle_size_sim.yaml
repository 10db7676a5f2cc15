# Finding 11 (simulation), fixed D/d = 13: smaller particles give a larger peak
# at larger h/d (step mass scaled with D^2: omitted, ~). The fixed-D half of the
# finding (D = 52 mm, d = 2, 3, 4 mm) is 11_particle_size_fixed_d_sim.yaml.
sweep:
  experiment: ../reference.yaml
  axes:
    - {key: tube.diameter, values: [0.026, 0.039, 0.052]}
    - {key: particles.diameter, values: [0.002, 0.003, 0.004]}
    - {key: protocol.step_mass, values: [~, ~, ~]}
  combine: zip
  realizations: 3
  seed: 1
