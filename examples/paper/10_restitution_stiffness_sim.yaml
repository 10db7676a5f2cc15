# Finding 10 (simulation): lower restitution weakens the effect (every pair at
# 0.5); softer particles (E = 1 GPa) weaken it too. Point 1 is the reference.
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - key: interactions
      values:
        - [{between: [glass, glass], friction: 0.4, restitution: 0.9}, {between: [glass, steel], friction: 0.45, restitution: 0.8}, {between: [glass, pmma], friction: 0.3, restitution: 0.85}]
        - [{between: [glass, glass], friction: 0.4, restitution: 0.5}, {between: [glass, steel], friction: 0.45, restitution: 0.5}, {between: [glass, pmma], friction: 0.3, restitution: 0.5}]
        - [{between: [glass, glass], friction: 0.4, restitution: 0.9}, {between: [glass, steel], friction: 0.45, restitution: 0.8}, {between: [glass, pmma], friction: 0.3, restitution: 0.85}]
    - {key: materials.glass.youngs_modulus, values: [10.0e9, 10.0e9, 1.0e9]}
  combine: zip
  realizations: 3
  seed: 1
