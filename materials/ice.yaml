# Water ice: Young's modulus, Poisson ratio, surface energy and density as used by Wada et al. (2007,
# ApJ 661, 320); grain radius, damping and rolling length kept at the silica values of this project
# so that the two materials differ only in what ice changes. SI units.
name: ice
grain_radius: 0.76e-6          # r [m]
density: 1000.0                # rho [kg/m^3]
youngs_modulus: 7.0e9          # Y [Pa]
poisson_ratio: 0.25            # nu
surface_energy: 0.1            # gamma [J/m^2]
damping_a_orig: 0.5e-9         # A [s]
rolling_yield_length: 3.2e-9   # xi_yield [m]
