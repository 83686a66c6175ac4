# The paper's design at a third of its sizes (N = 400 : 800 : 1200, the same 1 : 2 : 3 ratio), all five
# velocities, all three dampings, 3 orientations: 135 runs. With the early stop below it finishes in
# under an hour on 2 cores (`campaign run campaigns/reduced.yaml --dry-run` prints the estimate).
name: reduced
description: Umstaetter & Urbassek 2021 design at N = 400, 800, 1200; early stop
material: silica
store: ../store
axes:
  n_grains: [400, 800, 1200]
  filling_factor: [0.28]
  velocity: [10.0, 15.0, 20.0, 25.0, 30.0]
  damping_ratio: [0.5, 0.75, 1.0]
  repeats: 3
numerics:
  timestep: 50.0e-12
  duration: 20.0e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.25e-6
  friction: static
  early_stop:
    enabled: true
    settle_time: 2.0e-6
    check_interval: 0.25e-6
    outcome_tolerance: 0.01
    min_time: 4.0e-6
