"""``python -m pilsim.cli``: the same as ``pil``."""

from pilsim.cli import entry

entry()
