# Two realizations of the demo's high pour: the sweep whose estimate
# tests/runs/test_sweep.cpp checks against its measured time.
sweep:
  experiment: ../../../examples/demo/high_pour.yaml
  realizations: 2
  seed: 1
