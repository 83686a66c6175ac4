name: tiny_two_sizes
description: target 60 against projectiles of 60, 30 and 20 grains at 0.5-15 m/s, A_orig, 2 orientations
material: silica
axes:
  n_grains: [60]
  projectile_grains: [60, 30, 20]
  velocity: [0.5, 2.0, 4.0, 15.0]
  damping_ratio: [1.0]
  repeats: 2
numerics:
  timestep: 50.0e-12
  duration: 4.0e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.1e-6
  remove_departed: true
  early_stop: {enabled: true, settle_time: 0.5e-6, check_interval: 0.1e-6, min_time: 1.0e-6}
