# Sandpaper P40 wall (roughened runs only for h/d < 40: 6 steps)
# Derived from examples/lab/reference.yaml; only the lines marked 'changed' differ.
# The lab's reference experiment: 4 mm glass beads poured into the D = 52 mm
# smooth PMMA tube from the top of the 60 cm tube, 0.050 kg per step at
# 0.01 kg/s, 60 s per step, the step value the mean of its last 20 s. SI units.
experiment:
  name: wall_P40_lab
tube:
  diameter: 0.052          # m, inner
  length: 0.60             # m (the lab's tube)
  gap: 0.0005              # m between tube and base
  roughness: P40           # (changed) particle-wall friction from the preset, an assumption
  material: pmma
base:
  material: steel
particles:
  diameter: 0.004          # m
  material: glass
materials:
  glass: {youngs_modulus: 10.0e9, poisson_ratio: 0.2, density: 2500}
  steel: {youngs_modulus: 200.0e9, poisson_ratio: 0.3, density: 7800}
  pmma:  {youngs_modulus: 3.0e9, poisson_ratio: 0.4, density: 1180}
interactions:
  - {between: [glass, glass], friction: 0.4, restitution: 0.9}
  - {between: [glass, steel], friction: 0.45, restitution: 0.8}
  - {between: [glass, pmma], friction: 0.3, restitution: 0.85}
hopper:
  kind: conical            # the lab's conical hopper (point: grains released at rest in a disc)
  outlet_diameter: 0.0127  # m (Beverloo: ~0.01 kg/s for 4 mm beads)
  beverloo_c: 0.58
  beverloo_k: 1.5
  bulk_density: 1500       # kg/m^3
  spread_angle: 2          # deg: the stream's spread at the outlet (an assumption)
protocol:
  steps: 6                 # (changed)
  step_mass: 0.050         # kg (scaled with D^2 when omitted: 0.050 (D/0.052)^2)
  waiting_time: 60.0       # s
  averaging_window: 20.0   # s
  flux: 0.01               # kg/s (omit for the hopper's Beverloo flux)
  release_height: 0.60     # m above the base: the hopper at the tube's top
  radial_velocity: 0.0     # m/s
realizations: 1
seed: 1
numerics:
  contact_law: liggghts
