# rig calibrate realization_1/acquisition.lvm: noise from the first 1.9 s, ring-down after 1 pour(s).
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
    # base white_share: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # base pink_share: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # base hum_share: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # base mains_hz: not determined (the quiet stretch is 1.90 s; telling 1/f noise and mains from white takes 4 s)
    # base drift_per_second: not determined (the quiet stretch is 1.90 s; a drift against the 1/f noise takes 10 s)
    # base natural_frequency: not determined (one decay after a pour's last impact fits a free ring to the noise; its error can only be checked against another (log more pours))
    # base damping_ratio: not determined (one decay after a pour's last impact fits a free ring to the noise; its error can only be checked against another (log more pours))
    - {name: base, wall: base, direction: down, resolution: 0.00221971}
