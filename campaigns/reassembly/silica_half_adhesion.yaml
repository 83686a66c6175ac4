# Silica grains of Umstätter & Urbassek (2021), §2.2, with half the surface energy (the late re-assembly study). SI units.
name: silica_half_adhesion
grain_radius: 0.76e-6          # r [m]
density: 2000.0                # rho [kg/m^3]
youngs_modulus: 54.0e9         # Y [Pa]
poisson_ratio: 0.17            # nu
surface_energy: 0.025          # gamma [J/m^2]: half of silica's
damping_a_orig: 0.5e-9         # A_orig [s]
rolling_yield_length: 3.2e-9   # xi_yield [m]
