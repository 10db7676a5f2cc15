# Two realizations of the reference case's first step with 3 s windows: the
# jobs of bench/sweep/throughput.sh.
sweep:
  experiment: ../../examples/simulation/reference.yaml
  set: {protocol.steps: 1, protocol.waiting_time: 3, protocol.averaging_window: 1}
  realizations: 2
  seed: 1
