# The four cheapest trends of the paper against the reference, in the paper's
# simulated 30 cm column: 3 filling steps with full 60 s windows, 2 seeds.
# `bench/sweep/trends.sh` runs it and compares each case with the reference.
sweep:
  experiment: ../../examples/simulation/reference.yaml
  set: {protocol.steps: 3}
  axes:
    - cases:
        reference: {}
        rough_P40: {tube.roughness: P40}                           # finding 3 (experiment: about double; friction assumed)
        pour_3.5cm: {protocol.pour_height_above_surface: 0.035}    # finding 6: an order of magnitude weaker
        radial_0.1: {protocol.radial_velocity: 0.1}                # finding 7: strongly weaker
        restitution_0.5:                                           # finding 10: weaker
          interactions:
            - {between: [glass, glass], friction: 0.4, restitution: 0.5}
            - {between: [glass, steel], friction: 0.45, restitution: 0.5}
            - {between: [glass, pmma], friction: 0.3, restitution: 0.5}
  realizations: 2
  seed: 1
