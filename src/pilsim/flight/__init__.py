"""JSBSim adapter: load aircraft, set initial conditions, trim, step, read the state in SI.

The package imports nothing itself: :mod:`pilsim.flight.properties` is read by processes that
must not load JSBSim or the compiled kernels (:mod:`pilsim.bench.bare`). Import from the
modules: :mod:`~pilsim.flight.jsbsim_flight`, :mod:`~pilsim.flight.catalog`.
"""
