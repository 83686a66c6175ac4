# A test material that differs from silica in r, gamma and Y (and rho, nu), for the engine tests.
name: small_grain
grain_radius: 0.5e-6           # r [m]
density: 1500.0                # rho [kg/m^3]
youngs_modulus: 20.0e9         # Y [Pa]
poisson_ratio: 0.25            # nu
surface_energy: 0.1            # gamma [J/m^2]
damping_a_orig: 0.5e-9         # A [s]
rolling_yield_length: 2.0e-9   # xi_yield [m]
