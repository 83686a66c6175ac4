# The study of campaigns/paper.yaml with the reading that does best on the identification's table (README "The
# model", docs/model.md): the static sliding and twisting springs 4.5 times stiffer. Its purpose is alpha at the
# paper's three sizes, which decides whether this reading becomes the default. 4 orientations per set at the
# paper's 50 ps (the reading's timestep convergence was measured there, not at the study's 100 ps). About 19
# core-hours at the committed records' throughputs (`campaign run campaigns/identified.yaml --dry-run`).
name: identified
description: the study at the identified reading (static springs x 4.5), for alpha at the paper's sizes
material: silica
axes:
  n_grains: [1250, 2500, 3750]
  filling_factor: [0.28]
  velocity: [10.0, 15.0, 20.0, 25.0, 30.0]
  damping_ratio: [0.5, 0.75, 1.0]
  repeats: 4
numerics:
  timestep: 50.0e-12
  sliding_stiffness_factor: 4.5
  twisting_stiffness_factor: 4.5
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
