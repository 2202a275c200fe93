"""Warp kernels of the flow solver, one concept a module (no driver logic; each kernel
has a NumPy reference in the tests):

structs (grid struct, coefficients, time-scheme slots), fluxes (face fluxes), cut
(wing tangency, wake jump, Kutta), farfield, residual (residual and norms), march (the
residual and the x-diagonals in one pass of k-lanes, the CPU's form), body (the
fuselage's part), sweeps (the three ADI factors), timestep (parameters, time
levels, update, counters), loads (Cp, sectional loads, generalized forces,
harmonics), motion (prescribed motion), tridiag (batched line solves), anderson
(the steady march's mixing: history rows, inner products, the mixed state).
"""
