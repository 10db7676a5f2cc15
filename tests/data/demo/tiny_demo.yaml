# The page tests' scene: 40 grains of 2 mm glass per step into a D = 16 mm
# tube, 2 steps, short waits (a few seconds on one core).
experiment: {name: tiny demo}
tube: {diameter: 0.016, length: 0.08, gap: 0.0005, roughness: smooth, material: pmma}
base: {material: steel}
particles: {diameter: 0.002, material: glass}
materials:
  glass: {youngs_modulus: 1.0e9, poisson_ratio: 0.2, density: 2500}
  steel: {youngs_modulus: 200.0e9, poisson_ratio: 0.3, density: 7800}
  pmma:  {youngs_modulus: 3.0e9, poisson_ratio: 0.4, density: 1180}
interactions:
  - {between: [glass, glass], friction: 0.4, restitution: 0.5}
  - {between: [glass, steel], friction: 0.45, restitution: 0.5}
  - {between: [glass, pmma], friction: 0.3, restitution: 0.5}
protocol:
  steps: 2
  step_mass: 4.1888e-4      # 40 grains
  waiting_time: 0.4
  averaging_window: 0.1
  flux: 0.01
  release_height: 0.06
realizations: 1
seed: 3
sensors: {pre_record: 0.3, tare: 0.1}
