# The study of Umstätter & Urbassek (2021): 3 sizes x 5 velocities x 3 dampings x 10 orientations = 450 runs,
# each 1.2e6 steps of 50 ps (60 us), no early stop, with the default reading of the model (README "Model").
# About 80 core-hours at the throughput measured here (15, 10.5, 7.6 M particle-steps/s for N = 1250, 2500, 3750);
# `campaign run --dry-run` measures it on your machine.
name: paper
description: Umstaetter & Urbassek 2021, silica, phi = 0.28, head-on
material: silica
axes:
  n_grains: [1250, 2500, 3750]
  filling_factor: [0.28]
  velocity: [10.0, 15.0, 20.0, 25.0, 30.0]
  damping_ratio: [0.5, 0.75, 1.0]
  repeats: 10
numerics:
  timestep: 50.0e-12
  duration: 60.0e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.5e-6
  friction_mode: static
  early_stop:
    enabled: false
