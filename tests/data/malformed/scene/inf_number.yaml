materials:
  glass: {E: 1.0e10, nu: 0.2, rho: .inf}
interactions:
  - {between: [glass, glass], friction: 0.4, restitution: 0.9}
simulation:
  duration: 0.001
  timestep: 5.0e-7
walls:
  - {name: base, type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: glass}
particles:
  - {position: [0, 0, 0.003], velocity: [0, 0, -0.1], radius: 0.002, material: glass}
