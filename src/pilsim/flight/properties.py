"""JSBSim property names pilsim reads and writes, and their conversion to SI.

JSBSim works in feet, pounds, slugs and inches, and its structural frame has x aft, y right and
z up; pilsim's body axes have x forward, y right, z down (DESIGN.md).
"""

from __future__ import annotations

from pilsim.flight.overlay import FORCE_NAMES, MOMENT_NAMES
from pilsim.scenario.pilot import Control

CONTROL_PROPERTY = {
    Control.AILERON: "fcs/aileron-cmd-norm",
    Control.ELEVATOR: "fcs/elevator-cmd-norm",
    Control.RUDDER: "fcs/rudder-cmd-norm",
    Control.THROTTLE: "fcs/throttle-cmd-norm",
}
CONTROL_LIMITS = {
    Control.AILERON: (-1.0, 1.0),
    Control.ELEVATOR: (-1.0, 1.0),
    Control.RUDDER: (-1.0, 1.0),
    Control.THROTTLE: (0.0, 1.0),
}

FORCE_PROPERTIES = tuple(f"external_reactions/{n}/magnitude" for n in FORCE_NAMES)  # lbf
MOMENT_PROPERTIES = tuple(f"external_reactions/{n}/magnitude-lbsft" for n in MOMENT_NAMES)  # lbf ft

# (property, factor to SI) read each frame, in the order of AircraftMotion's fields.
POSITION = ("position/lat-geod-rad", "position/long-gc-rad", "position/h-sl-ft", "position/h-agl-ft")
ATTITUDE = ("attitude/phi-rad", "attitude/theta-rad", "attitude/psi-rad")
VELOCITY_BODY = ("velocities/u-fps", "velocities/v-fps", "velocities/w-fps")
CAS = "velocities/vc-kts"
ALPHA, BETA = "aero/alpha-rad", "aero/beta-rad"
FORCE_TOTAL = ("forces/fbx-total-lbs", "forces/fby-total-lbs", "forces/fbz-total-lbs")
MASS = "inertia/mass-slugs"
RATES = ("velocities/p-rad_sec", "velocities/q-rad_sec", "velocities/r-rad_sec")
RATE_DOTS = ("accelerations/pdot-rad_sec2", "accelerations/qdot-rad_sec2", "accelerations/rdot-rad_sec2")
EYEPOINT = ("metrics/eyepoint-x-in", "metrics/eyepoint-y-in", "metrics/eyepoint-z-in")
CG = ("inertia/cg-x-in", "inertia/cg-y-in", "inertia/cg-z-in")
A_PILOT = (
    "accelerations/a-pilot-x-ft_sec2",
    "accelerations/a-pilot-y-ft_sec2",
    "accelerations/a-pilot-z-ft_sec2",
)
