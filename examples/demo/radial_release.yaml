# Teaching demo: as high_pour, but each grain leaves the hopper with a random
# radial velocity of 0.1 m/s (the paper's finding 7): the grains hit the wall
# on the way down and the upward push on the wall weakens.
experiment: {name: radial release (0.1 m/s)}
tube: {diameter: 0.032, length: 0.20, gap: 0.0005, roughness: smooth, material: pmma}
base: {material: steel}
particles: {diameter: 0.005, material: glass}
materials:
  glass: {youngs_modulus: 1.0e9, poisson_ratio: 0.2, density: 2500}
  steel: {youngs_modulus: 200.0e9, poisson_ratio: 0.3, density: 7800}
  pmma:  {youngs_modulus: 3.0e9, poisson_ratio: 0.4, density: 1180}
interactions:
  - {between: [glass, glass], friction: 0.4, restitution: 0.9}
  - {between: [glass, steel], friction: 0.45, restitution: 0.8}
  - {between: [glass, pmma], friction: 0.3, restitution: 0.85}
# Released over a disc of 12 mm radius (as every preset, for a fair
# comparison), as the paper's simulations release at random points across
# the column.
hopper: {outlet_diameter: 0.02, release_radius: 0.012}  # a 20 mm outlet delivers the 0.04 kg/s (Beverloo)
protocol:
  steps: 2
  step_mass: 0.024         # kg, about 147 grains
  waiting_time: 1.5        # s
  averaging_window: 0.5    # s
  flux: 0.04               # kg/s
  release_height: 0.20     # m above the base: the tube's top
  radial_velocity: 0.1     # m/s, random direction
realizations: 1
seed: 1
sensors: {pre_record: 0.5, tare: 0.25}
