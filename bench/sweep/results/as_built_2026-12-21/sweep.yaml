# The rig as the lab built it against the paper's simulation (issue 30), on
# the reference case: 3 filling steps with full 60 s windows, 2 seeds each.
#   lab_60cm: the lab's geometry, the 60 cm tube filled from its top;
#   conical:  the lab's conical hopper (grains leave the effective opening at
#             0.19 m/s, spread over 2 deg) instead of grains released at rest;
#   hanging:  the tube hanging on its 40 Hz wall mount instead of rigid
#             (sleeping grains keep their frozen wall contacts).
# Compare: /usr/bin/python3 bench/sweep/compare_cases.py OUT
sweep:
  experiment: ../../examples/simulation/reference.yaml
  set: {protocol.steps: 3}
  axes:
    - cases:
        reference: {}
        lab_60cm: {tube.length: 0.60, protocol.release_height: 0.60}
        conical: {hopper.kind: conical}
        hanging: {tube.hanging: true}
  realizations: 2
  seed: 1
