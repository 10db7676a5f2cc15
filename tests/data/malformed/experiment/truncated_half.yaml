# A tiny stepwise filling for tests: 2 mm beads in a D = 16 mm tube, 2 steps of
# 40 grains, short waits, low restitution so that each step settles quickly.
experiment: {name: tiny}
tube: {diameter: 0.016, length: 0.08, gap: 0.0005, roughness: smooth, material: pmma}
base: {material: steel}
particles: {diameter: 0.002, material: glass}
materials:
  glass: {youngs_modulus: 10.0e9, poisson_ratio: 0.2, density: 2500}
  steel: {youngs_modulus: 200.0e9, poisson_ratio: 0.3, density: 7800}
  pmma:  {youngs_