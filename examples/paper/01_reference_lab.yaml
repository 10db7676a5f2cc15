# Finding 1 (experiment): the reference case in the lab's geometry: the 60 cm
# tube filled from its top at 60 cm; 10 steps, 5 realizations as in Fig. 1c.
# Expected: an upward wall force of about 0.1 M g at small h/d, Janssen later.
sweep:
  experiment: ../lab/reference.yaml
  realizations: 5
  seed: 1
