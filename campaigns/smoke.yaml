# A tiny campaign that runs the whole pipeline in well under 3 minutes on 2 cores (`make smoke`, CI).
name: smoke
description: tiny silica aggregates, two sizes, two velocities, two dampings, two orientations
material: silica
store: ../store
axes:
  n_grains: [100, 200]
  filling_factor: [0.28]
  velocity: [2.0, 10.0]
  damping_ratio: [0.5, 1.0]
  repeats: 2
numerics:
  timestep: 50.0e-12
  duration: 4.0e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.1e-6
  friction: static
  remove_departed: true
  early_stop:
    enabled: true
    settle_time: 0.5e-6
    check_interval: 0.1e-6
    min_time: 1.0e-6
