# Finding 9 (simulation): higher particle-particle friction gives a
# monotonically stronger effect, its peak in place; particle-wall friction
# acts non-monotonically and moves the peak. Each value is the whole
# interactions list (a list is replaced, not merged).
sweep:
  experiment: ../simulation/reference.yaml
  axes:
    - key: interactions
      values:
        - [{between: [glass, glass], friction: 0.2, restitution: 0.9}, {between: [glass, steel], friction: 0.45, restitution: 0.8}, {between: [glass, pmma], friction: 0.3, restitution: 0.85}]
        - [{between: [glass, glass], friction: 0.4, restitution: 0.9}, {between: [glass, steel], friction: 0.45, restitution: 0.8}, {between: [glass, pmma], friction: 0.3, restitution: 0.85}]
        - [{between: [glass, glass], friction: 0.6, restitution: 0.9}, {between: [glass, steel], friction: 0.45, restitution: 0.8}, {between: [glass, pmma], friction: 0.3, restitution: 0.85}]
        - [{between: [glass, glass], friction: 0.4, restitution: 0.9}, {between: [glass, steel], friction: 0.45, restitution: 0.8}, {between: [glass, pmma], friction: 0.1, restitution: 0.85}]
        - [{between: [glass, glass], friction: 0.4, restitution: 0.9}, {between: [glass, steel], friction: 0.45, restitution: 0.8}, {between: [glass, pmma], friction: 0.6, restitution: 0.85}]
  realizations: 3
  seed: 1
