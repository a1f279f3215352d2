"""JSBSim adapter: load aircraft, set initial conditions, trim, step, read the state in SI."""

from pilsim.flight.catalog import AircraftSource, resolve_aircraft, shipped_aircraft
from pilsim.flight.jsbsim_flight import FlightSetupError, JSBSimFlight

__all__ = ["AircraftSource", "FlightSetupError", "JSBSimFlight", "resolve_aircraft", "shipped_aircraft"]
