"""The error that bad identification input raises."""

from __future__ import annotations


class IdentificationError(ValueError):
    """Bad input to an identification routine: the message names the quantity and the problem.

    Raised, for example, for frequencies that do not fit a whole number of periods in the
    analysis window, a record shorter than the test, sample rates that do not match, or a
    channel whose input has no component at a test frequency. It is a :class:`ValueError`, so
    callers that treat every bad value alike need no special case.
    """
