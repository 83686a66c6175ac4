# The study of Umstätter & Urbassek (2021): 3 sizes x 5 velocities x 3 dampings x 10 orientations = 450 runs,
# with the default reading of the model (README "The model") and the study's protocol: 100 ps steps (the paper's 50 ps
# halved in cost within the timestep convergence study, benchmarks/results/timestep_convergence.md), at most 60 us,
# ended once N_s and X have settled, and fragments that have left for good taken out of the integration (README
# "Sweep files"; a sweep's defaults are the paper's own protocol, 60 us of 50 ps steps; benchmarks/paper_cost.py
# measures what this protocol costs in N_s and X against it). Runs go orientation by orientation, so a part of the campaign is a balanced design;
# `campaign run --dry-run` says what it costs on your machine.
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
  timestep: 100.0e-12
  remove_departed: true
  duration: 60.0e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.25e-6
  early_stop:
    enabled: true
    settle_time: 1.0e-6
    check_interval: 0.25e-6
    outcome_tolerance: 0.01
    internal_energy_limit: 2.0
    min_time: 3.0e-6
