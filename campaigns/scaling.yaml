# A scaling study that runs in well under an hour on 2 cores: small aggregates (N = 150 ... 1200)
# at velocities where E / (E_sep (2N)^(2/3)) overlaps between the sizes, two dampings,
# 4 orientations: 160 runs. `make figures` then fits alpha and beta from the store.
name: scaling
description: small silica aggregates over the paper's range of E/(E_sep (2N)^(2/3)); early stop
material: silica
store: ../store
axes:
  n_grains: [150, 300, 600, 1200]
  filling_factor: [0.28]
  velocity: [5.0, 7.0, 10.0, 14.0, 20.0]
  damping_ratio: [0.5, 1.0]
  repeats: 4
numerics:
  timestep: 50.0e-12
  duration: 10.0e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.25e-6
  friction: static
  early_stop:
    enabled: true
    settle_time: 2.0e-6
    check_interval: 0.25e-6
    outcome_tolerance: 0.01
    min_time: 4.0e-6
