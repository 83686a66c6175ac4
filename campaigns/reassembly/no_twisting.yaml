# The late re-assembly study (benchmarks/reassembly.py): the twisting resistance (Eq. 12) switched off.
# Everything else is campaigns/paper.yaml's protocol, on the sets where the paper's runs re-assemble most
# after 3 us (N = 1250 at 10 and 15 m/s), at both ends of the damping range, orientations 0 and 1.
name: reassembly_no_twisting
description: late re-assembly, the twisting resistance (Eq. 12) switched off
material: silica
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
  channels:
    twisting: false
  early_stop:
    enabled: true
    settle_time: 1.0e-6
    check_interval: 0.25e-6
    outcome_tolerance: 0.01
    internal_energy_limit: 2.0
    min_time: 3.0e-6
