"""Pilots: scripted inputs (more kinds plug in here)."""

from pilsim.pilot.scripted import ScriptedPilot

__all__ = ["ScriptedPilot", "make_pilot"]


def make_pilot(config):
    """Build the pilot block the ``[pilot]`` table describes."""
    if config.kind == "scripted":
        return ScriptedPilot(config)
    raise ValueError(f"unknown pilot kind {config.kind!r}")
