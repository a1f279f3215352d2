"""Where compiled kernels are cached, and the key that says whether a cached build is current.

Both numba's JIT cache (:mod:`pilsim.jit`) and the ahead-of-time builds (:mod:`pilsim.aot`) live
under :func:`cache_root`, in folders named by :func:`source_key`, the hash of every source file a
kernel may use: an edit of any of them gives a new folder, so a stale kernel never runs.
"""

from __future__ import annotations

import hashlib
import os
import platform
import sys
from functools import cache
from pathlib import Path

__all__ = ["cache_root", "source_key"]

_PACKAGE = Path(__file__).resolve().parent

# Subpackages no kernel imports from: their edits keep the compiled kernels (a kernel that starts
# importing from one of them must take it off this list).
_NOT_IN_KERNELS = ("cli", "report", "tuning", "ident", "batch", "bench", "metrics", "edges", "record")


@cache
def source_key() -> str:
    """Hash of the kernels' Python source (the package less :data:`_NOT_IN_KERNELS`), numba's,
    numpy's and Python's versions and the machine."""
    digest = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        if path.relative_to(_PACKAGE).parts[0] in _NOT_IN_KERNELS:
            continue
        digest.update(str(path.relative_to(_PACKAGE)).encode())
        digest.update(path.read_bytes())
    from importlib.metadata import PackageNotFoundError, version

    for name in ("numba", "numpy", "llvmlite"):
        try:
            digest.update(f"{name}={version(name)}".encode())
        except PackageNotFoundError:
            digest.update(f"{name}=none".encode())
    digest.update(f"{sys.version}|{platform.machine()}|{platform.system()}".encode())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    """``$PILSIM_CACHE_DIR``, else ``~/.cache/pilsim``: compiled kernels of this user."""
    configured = os.environ.get("PILSIM_CACHE_DIR")
    return Path(configured) if configured else Path.home() / ".cache" / "pilsim"
