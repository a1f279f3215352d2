"""Find an aircraft definition: a scenario's folder, the project's ``aircraft/``, or JSBSim's own."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import jsbsim


@dataclass(frozen=True)
class AircraftSource:
    """Where an aircraft's files are.

    Attributes
    ----------
    name : str
        Model name (``<name>/<name>.xml``).
    xml_path : Path
        The aircraft definition file.
    shipped : bool
        True when it is one of the JSBSim package's own aircraft.
    """

    name: str
    xml_path: Path
    shipped: bool


def jsbsim_root() -> Path:
    """Return the root folder of the installed JSBSim data (aircraft, engine, systems)."""
    return Path(jsbsim.get_default_root_dir())


def shipped_aircraft() -> list[str]:
    """Return the names of the aircraft shipped with the installed jsbsim package."""
    folder = jsbsim_root() / "aircraft"
    return sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.xml").is_file())


def resolve_aircraft(name: str, search_dirs: list[Path]) -> AircraftSource | None:
    """Find the aircraft called ``name``.

    Parameters
    ----------
    name : str
        Aircraft model name.
    search_dirs : list of Path
        Folders searched in order before JSBSim's shipped aircraft; each may hold
        ``<name>/<name>.xml``.

    Returns
    -------
    AircraftSource or None
        None when no folder has it.
    """
    if not name or "/" in name or "\\" in name or name.startswith("."):
        return None
    for folder in search_dirs:
        candidate = folder / name / f"{name}.xml"
        if candidate.is_file():
            return AircraftSource(name=name, xml_path=candidate, shipped=False)
    candidate = jsbsim_root() / "aircraft" / name / f"{name}.xml"
    if candidate.is_file():
        return AircraftSource(name=name, xml_path=candidate, shipped=True)
    return None
