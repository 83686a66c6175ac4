# The late re-assembly study (benchmarks/reassembly.py): half the surface energy (gamma = 0.025 J/m^2): half the adhesion force, E_break x 0.31.
# Everything else is campaigns/paper.yaml's protocol, on the sets where the paper's runs re-assemble most
# after 3 us (N = 1250 at 10 and 15 m/s), at both ends of the damping range, orientations 0 and 1.
name: reassembly_half_adhesion
description: 'late re-assembly, half the surface energy (gamma = 0.025 J/m^2): half the adhesion force, E_break x 0.31'
material: silica_half_adhesion.yaml
axes:
  n_grains: [1250]
  filling_factor: [0.28]
  velocity: [10.0, 15.0]
  damping_ratio: [0.5, 1.0]
  repeats: 2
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
