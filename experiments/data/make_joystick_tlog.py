"""Write experiments/data/joystick.tlog: 30 s of MANUAL_CONTROL at 20 Hz, as a ground station logs it.

The stick makes a roll doublet at 3 s, a slow roll sine from 10 s and a pitch pulse at 22 s; the
throttle sits at mid travel. Run from the repository root: ``python experiments/data/make_joystick_tlog.py``.
"""

from __future__ import annotations

import math
import struct
from pathlib import Path

from pymavlink.dialects.v10 import ardupilotmega as mavlink

RATE_HZ = 20.0
DURATION_S = 30.0
T0_US = 1_765_000_000_000_000  # an arbitrary wall-clock start, as in a real log


def stick(t: float) -> tuple[int, int, int]:
    """(x pitch, y roll, r yaw) in MANUAL_CONTROL units (-1000..1000) at log time ``t``."""
    roll = 0.0
    if 3.0 <= t < 4.0:
        roll = 300.0
    elif 4.0 <= t < 5.0:
        roll = -300.0
    elif 10.0 <= t < 20.0:
        roll = 200.0 * math.sin(2.0 * math.pi * 0.25 * (t - 10.0))
    pitch = -150.0 if 22.0 <= t < 23.5 else 0.0
    return int(round(pitch)), int(round(roll)), 0


def main() -> None:
    mav = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    out = Path(__file__).with_name("joystick.tlog")
    with out.open("wb") as stream:
        for k in range(int(DURATION_S * RATE_HZ) + 1):
            t = k / RATE_HZ
            x, y, r = stick(t)
            packet = mav.manual_control_encode(1, x, y, 500, r, 0).pack(mav)
            stream.write(struct.pack(">Q", T0_US + round(t * 1e6)) + packet)
    print(f"wrote {out} ({out.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
