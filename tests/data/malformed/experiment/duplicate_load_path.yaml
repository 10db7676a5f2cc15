# Two load paths with one name: each names its own record file and HDF5 group,
# so the second is refused (file, line, key).
experiment: {name: tiny}
tube: {diameter: 0.016, length: 0.08, gap: 0.0005, roughness: smooth, material: pmma}
base: {material: steel}
particles: {diameter: 0.002, material: glass}
materials:
  glass: {youngs_modulus: 10.0e9, poisson_ratio: 0.2, density: 2500}
  steel: {youngs_modulus: 200.0e9, poisson_ratio: 0.3, density: 7800}
  pmma:  {youngs_modulus: 3.0e9, poisson_ratio: 0.4, density: 1180}
interactions:
  - {between: [glass, glass], friction: 0.4, restitution: 0.3}
  - {between: [glass, steel], friction: 0.45, restitution: 0.3}
  - {between: [glass, pmma], friction: 0.3, restitution: 0.3}
hopper: {outlet_diameter: 0.008}
protocol:
  steps: 2
  step_mass: 4.1888e-4      # 40 grains of 2 mm glass
  waiting_time: 0.4
  averaging_window: 0.1
  flux: 0.01
  release_height: 0.04
realizations: 1
seed: 5
sensors:
  pre_record: 0.5
  tare: 0.25
  paths:
    - {name: wall, wall: tube, direction: up}
    - {name: wall, wall: base, direction: down}
