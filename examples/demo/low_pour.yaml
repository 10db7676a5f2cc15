# Teaching demo: the same tube and grains as high_pour, poured from 2 cm
# above the free surface (the hopper follows the surface, as the paper's
# H = 3.5 cm case): the grains land with little speed and the upward push fades.
experiment: {name: low pour (2 cm above the surface)}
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
# Released over a disc of 12 mm radius, as every preset and as the paper's
# simulations release at random points across the column: from a point 2 cm
# above the surface the heap under it reaches the release point and some
# grains never find room (2-5 % in 3 of 4 seeds; rig run warns of a step that
# pours less than 98 % of its mass).
hopper: {outlet_diameter: 0.02, release_radius: 0.012}  # a 20 mm outlet delivers the 0.04 kg/s (Beverloo)
protocol:
  steps: 2
  step_mass: 0.024         # kg, about 147 grains
  waiting_time: 1.5        # s
  averaging_window: 0.5    # s
  flux: 0.04               # kg/s
  release_height: 0.20     # m above the base (unused: pour_height_above_surface)
  pour_height_above_surface: 0.02   # m above the free surface
realizations: 1
seed: 1
sensors: {pre_record: 0.5, tare: 0.25}
