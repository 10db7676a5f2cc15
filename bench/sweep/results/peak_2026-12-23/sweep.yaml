# The paper's central result (its Figs. 6-7): the reverse-Janssen curve of the
# reference through its peak, against the same fill poured from 3.5 cm above
# the free surface. All 10 filling steps with full 60 s windows (h/d up to
# about 39), 3 realizations per case. `bench/sweep/peak.sh` runs it,
# resumable and across machines.
sweep:
  experiment: ../../examples/simulation/reference.yaml
  axes:
    - cases:
        reference: {}                                              # release at the column's top, 0.30 m
        pour_3.5cm: {protocol.pour_height_above_surface: 0.035}    # Fig. 6's lowest pour
  realizations: 3
  seed: 1
