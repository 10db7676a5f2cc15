# rig calibrate /work/campaigns/shipped/lab_wall_P40/realization_1/acquisition.lvm: noise from the first 1.9 s, ring-down after 2 pour(s).
# Paste into an experiment file (it replaces its sensors section).
sensors:
  sample_rate: 2000
  paths:
    # wall white_share: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # wall pink_share: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # wall hum_share: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # wall mains_hz: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # wall drift_per_second: not determined (the quiet stretch is 1.90 s; a drift against the 1/f noise takes 10 s)
    # wall natural_frequency: not determined (one decay after a pour's last impact fits a free ring to the noise; its error can only be checked against another (log more pours))
    # wall damping_ratio: not determined (one decay after a pour's last impact fits a free ring to the noise; its error can only be checked against another (log more pours))
    - {name: wall, wall: tube, direction: up, resolution: 0.000973309}
    # base mount ring-down 78.393 +- 0.73 Hz, damping ratio 0.0545 +- 0.011 (one fit over 2 of 2 free decays, each from a pour's last impact; ring 10.0 to 14.4 times the noise; frequency error widened 1.63x by the decays' scatter and 1.84x for its 1 degree of freedom; damping error widened 1.94x by the decays' scatter and 1.84x for its 1 degree of freedom)
    # base white_share: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # base pink_share: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # base hum_share: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # base mains_hz: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # base drift_per_second: not determined (the quiet stretch is 1.90 s; a drift against the 1/f noise takes 10 s)
    - {name: base, wall: base, direction: down, resolution: 0.00221971, natural_frequency: 78.3926, damping_ratio: 0.0544914}
