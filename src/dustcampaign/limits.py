"""Upper bounds on what a user's input may ask for, each with the reason it is where it is.

Numbers only: the modules that read input (yamlfile, sweep) refuse what exceeds them.
"""

from __future__ import annotations

# A sweep or material file is a few kilobytes (campaigns/paper.yaml: 0.7 kB; a sweep listing 10 000
# seeds: 60 kB). Past this size a file is not a sweep, and refusing it before parsing keeps the
# refusal instant (PyYAML reads about 1 MB/s).
MAX_YAML_BYTES = 1024 * 1024

# Nodes of a YAML document counted with every alias expanded: a real sweep has a few hundred; an
# alias bomb ("billion laughs") has billions, which the line-number mapper and pydantic would walk.
MAX_YAML_NODES = 100_000

# Grains per aggregate, from memory: 2 GB per run (one core's share of a typical cluster node).
# Measured on short collisions at N = 1000, 4000 and 16 000: the engine's peak grows by 1.5 kB per
# atom (positions, neighbour lists, contact history), 3 kB per grain of N as the two aggregates hold
# 2N atoms; writing and analysing run.h5 in the worker, after the engine has ended, by at most 1.6 kB
# per atom; both above ~250 MB of fixed cost (MPI, LIGGGHTS, numpy, h5py). 250 MB + 3.2 kB N <= 2 GB
# gives N <= 550 000; the bound leaves a margin below that.
MAX_GRAINS = 500_000

# Orientations per point of a sweep (repeats: N expands to seeds 0 .. N-1): the paper uses 10.
MAX_REPEATS = 10_000

# Runs one sweep expands to: the paper's study is 450. Expanding, hashing and listing a million
# specs takes minutes and gigabytes before anything runs; no campaign on one store needs that many.
MAX_RUNS = 100_000

# Steps of one engine run, and its thermo, dump and check periods in steps: LIGGGHTS 3.8 reads each as a
# C int (`run N`, `thermo N`, `dump ... N`); past 2^31 - 1 it refuses the deck ("Illegal thermo command").
MAX_ENGINE_STEPS = 2**31 - 1

# Young's modulus of a material [Pa]: diamond's, the stiffest solid, is 1.1e12; a value far beyond
# that is a typo, and at 1e300 the derived quantities (Eq. 14 squares M) overflow a float.
MAX_YOUNGS_MODULUS = 1e13

# The equilibrium overlap delta_0 of two grains, as a fraction of the grain radius: the contact law
# (Eqs. 2 and 6) holds for delta_0 << r (silica: 6e-4 r); an aggregate of grains overlapping by more
# cannot be built, and that error would blame its filling factor.
MAX_OVERLAP_FRACTION = 0.1
