"""pilsim: a pilot-in-the-loop motion-simulation lab.

JSBSim flies the aircraft; a motion-cueing algorithm and a hexapod platform model turn its motion
into simulator motion; vestibular models judge what the pilot perceives in both.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("pilsim")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
