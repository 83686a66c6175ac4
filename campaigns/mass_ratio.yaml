# Beyond the paper: a target of N = 2500 grains against projectiles of 2500, 1250, 625, 300 and 150 grains
# (mass ratios 1 to 0.06) at 5, 10, 20 and 30 m/s, A = A_orig, 4 orientations: 5 x 4 x 4 = 80 runs, with the
# study's protocol, that of campaigns/paper.yaml (100 ps steps, at most 60 us, ended once the outcome has settled,
# departed fragments removed). The projectile of 2500 grains is the target's rotated copy, the paper's
# collision: those runs are the paper's own specs at 10, 20 and 30 m/s (the same run ids under the same code
# and engine versions). Each run is classified
# (sticking, bouncing, mass transfer, erosion, fragmentation; analysis/mass_transfer.py) and the map of the
# classes, the target's mass gain or loss and the collapse onto the equal sizes are in `campaign figures`.
# `campaign run campaigns/mass_ratio.yaml --dry-run` says what it costs on your machine.
name: mass_ratio
description: target N = 2500 against projectiles of 2500-150 grains, silica, phi = 0.28, head-on, A_orig
material: silica
axes:
  n_grains: [2500]
  projectile_grains: [2500, 1250, 625, 300, 150]
  filling_factor: [0.28]
  velocity: [5.0, 10.0, 20.0, 30.0]
  damping_ratio: [1.0]
  repeats: 4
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
