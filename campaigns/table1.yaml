# The paper's Table 1 case: N = 1250, v = 20 m/s, A = 0.5 and 1.0 A_orig, ten orientations, run to
# 2.5 us (Table 1 is taken at 2 us): 20 runs, a few minutes on 2 cores. `make figures` then writes
# figures/table1/table1_vs_paper.md, our energy balance next to the paper's.
name: table1
description: the collision of the paper's Table 1 and Figs. 9-10, ten orientations
material: silica
store: ../store
axes:
  n_grains: [1250]
  filling_factor: [0.28]
  velocity: [20.0]
  damping_ratio: [0.5, 1.0]
  repeats: 10
numerics:
  timestep: 50.0e-12
  duration: 2.5e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.1e-6
  friction: static
