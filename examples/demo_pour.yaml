# Demo: 300 glass beads (d = 4 mm) poured into the D = 52 mm PMMA tube onto the
# steel base, with the paper's material table. This is `rig run`'s embedded
# default until the full experiment protocol lands.
scene:
  duration: 0.5               # s: fall from up to ~12 cm and settle
  gravity: [0, 0, -9.81]      # m/s^2
  # timestep omitted: the automatic stable bound is used
materials:
  glass: {youngs_modulus: 10.0e9, poisson_ratio: 0.2, density: 2500}
  steel: {youngs_modulus: 200.0e9, poisson_ratio: 0.3, density: 7800}
  pmma:  {youngs_modulus: 3.0e9, poisson_ratio: 0.4, density: 1180}
interactions:
  - {between: [glass, glass], friction: 0.4, restitution: 0.9}
  - {between: [glass, steel], friction: 0.45, restitution: 0.8}
  - {between: [glass, pmma], friction: 0.3, restitution: 0.85}
walls:
  - {name: base, type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: steel}
  # The tube hangs 0.5 mm above the base: its own load path.
  - {name: tube, type: cylinder, point: [0, 0, 0], axis: [0, 0, 1], radius: 0.026, material: pmma,
     axial_extent: [0.0005, 0.3]}
fill:
  - {count: 300, radius: 0.002, material: glass, center: [0, 0], region_radius: 0.025,
     z_min: 0.06, z_max: 0.2, speed: 0.2, seed: 7}
output:
  trajectory_interval: 0.01   # s
  wall_force_interval: 5.0e-4 # s (one sample per 1/2000 s)
# The lab's acquisition: two strain gauges per load path at 2000 Hz, tared on
# an unloaded pre-record; writes acquisition.lvm (LabVIEW), acquisition.csv
# (catman) and truth.csv (the DEM force per sample period).
sensors:
  sample_rate: 2000     # Hz
  seed: 1
  pre_record: 2.0       # s unloaded before the pour
  tare: 1.0             # s
  decimal_separator: ","
  paths:
    - {name: wall, wall: tube, direction: up, resolution: 0.001, natural_frequency: 40, damping_ratio: 0.05, effective_mass: 0.4}
    - {name: base, wall: base, direction: down, resolution: 0.0023, natural_frequency: 80, damping_ratio: 0.05, effective_mass: 1.0}
