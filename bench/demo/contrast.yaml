# Does the demo's lesson hold beyond one realization? high_pour against the
# same scene poured 2 cm above the surface (low_pour: both release over the
# same 12 mm disc), 8 seeds each.
# rig sweep bench/demo/contrast.yaml --out out/demo_contrast -n 2
# /usr/bin/python3 bench/sweep/compare_cases.py out/demo_contrast high
sweep:
  experiment: ../../examples/demo/high_pour.yaml
  axes:
    - cases:
        high: {}
        low: {protocol.pour_height_above_surface: 0.02}
  realizations: 8
