# Finding 3 (experiment): with rough walls (sandpaper P120 and P40) the lab
# measured about double the smooth PMMA's peak wall force. Lab geometry; 10
# steps (h/d up to about 40, as far as the paper's rough-wall runs go); 3
# realizations. The rough walls' particle-wall friction (0.6 for P120, 0.8 for
# P40) is an assumption, not a measured value: the paper did not measure it,
# no run here has shown that these presets double the peak, and the paper
# reports that its simulations disagree with this experiment. Override
# tube.roughness's friction with a value of your own to test one.
sweep:
  experiment: ../lab/reference.yaml
  set: {protocol.steps: 10}
  axes:
    - {key: tube.roughness, values: [smooth, P120, P40]}
  realizations: 3
  seed: 1
