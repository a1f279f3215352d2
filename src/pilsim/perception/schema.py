"""JSON Schema of the cue-fidelity metrics that :func:`cue_fidelity_metrics` returns.

The runner writes this dict into ``metrics.json`` (under a key of its choosing); reports read it.
Every unit is in the key name; ``null`` marks a value that is undefined for the data (e.g. a
correlation of an axis without motion). The schema is built by a function so that no mutable dict
lives at module level.
"""

from __future__ import annotations

from typing import Any

SCHEMA_ID = "pilsim.perception.cue_fidelity"
SCHEMA_VERSION = 1

LINEAR_AXES = ("x", "y", "z")
"""Specific-force axes (body x forward, y right, z down), unit m/s²."""
ANGULAR_AXES = ("roll", "pitch", "yaw")
"""Angular-rate axes (p, q, r), unit rad/s."""
AXES = LINEAR_AXES + ANGULAR_AXES


# Small factories instead of shared dicts, so every schema is a fresh tree.
def _number() -> dict[str, Any]:
    return {"type": "number"}


def _number_or_null() -> dict[str, Any]:
    return {"type": ["number", "null"]}


def _count() -> dict[str, Any]:
    return {"type": "integer", "minimum": 0}


def _duration() -> dict[str, Any]:
    return {"type": "number", "minimum": 0}


def axis_fields(unit: str) -> dict[str, tuple[dict[str, Any], str]]:
    """Per-axis keys for an axis measured in ``unit`` ("mps2" or "radps"): key -> (type, text)."""
    return {
        f"threshold_{unit}": (
            _number(), "perception threshold used, after the multiple-stimuli factor"),
        f"rms_aircraft_{unit}": (_number(), "RMS of the aircraft perceived cue"),
        f"rms_simulator_{unit}": (_number(), "RMS of the simulator perceived cue"),
        f"rms_error_{unit}": (_number(), "RMS of simulator minus aircraft perceived cue"),
        "correlation": (_number_or_null(), "Pearson correlation at zero lag"),
        "peak_correlation": (
            _number_or_null(), "Pearson correlation at the estimated lag (signed)"),
        "gain": (
            _number_or_null(),
            "least-squares slope of simulator on aircraft cue after aligning by the lag"),
        "lag_s": (
            _number_or_null(),
            "lag at the cross-correlation magnitude peak, parabola-refined; positive = "
            "simulator late"),
        "false_cue_count": (_count(), "number of false-cue events"),
        "false_cue_duration_s": (_duration(), "total duration of false-cue events"),
        "missing_cue_count": (_count(), "number of missing-cue events"),
        "missing_cue_duration_s": (_duration(), "total duration of missing-cue events"),
        "aircraft_perceived_duration_s": (
            _duration(), "time the aircraft cue is above threshold"),
        "simulator_perceived_duration_s": (
            _duration(), "time the simulator cue is above threshold"),
    }


def overall_fields() -> dict[str, tuple[dict[str, Any], str]]:
    """Keys of the ``overall`` block: key -> (type, text)."""
    return {
        "specific_force_rms_error_mps2": (
            _number(), "RMS over time of the 3-vector perceived specific-force error norm"),
        "angular_rate_rms_error_radps": (
            _number(), "RMS over time of the 3-vector perceived angular-rate error norm"),
        "false_cue_count": (_count(), "false-cue events summed over the six axes"),
        "false_cue_duration_s": (_duration(), "false-cue durations summed over the six axes"),
        "false_cue_any_axis_count": (_count(), "events of the union over axes of false cues"),
        "false_cue_any_axis_duration_s": (
            _duration(), "time with a false cue on at least one axis"),
        "missing_cue_count": (_count(), "missing-cue events summed over the six axes"),
        "missing_cue_duration_s": (_duration(), "missing-cue durations summed over the six axes"),
        "missing_cue_any_axis_count": (_count(), "events of the union over axes of missing cues"),
        "missing_cue_any_axis_duration_s": (
            _duration(), "time with a missing cue on at least one axis"),
    }


def header_fields() -> dict[str, tuple[dict[str, Any], str]]:
    """Top-level scalar keys: key -> (type, text)."""
    return {
        "schema": ({"const": SCHEMA_ID}, "schema identifier"),
        "schema_version": ({"const": SCHEMA_VERSION}, "schema version"),
        "model": (
            {"enum": ["telban_cardullo", "young_meiry"]}, "vestibular model parameter set"),
        "otolith_gain": (
            {"enum": ["unity_mid_band", "as_published"]}, "otolith output scaling"),
        "n_samples": (_count(), "number of samples compared"),
        "dt_s": (_number(), "sample interval"),
        "duration_s": (_duration(), "n_samples times dt_s"),
        "multiple_stimuli_factor": (_number(), "factor applied to every threshold"),
        "min_cue_duration_s": (_duration(), "shortest false or missing cue event counted"),
        "max_lag_s": (_duration(), "largest lag searched"),
        "specific_force_reference": (
            {"enum": ["first_sample", "given"]},
            "what was subtracted from perceived specific force before comparing: each "
            "stream's first sample (its trimmed steady state) or references given by the caller"),
    }


def _object(fields: dict[str, tuple[dict[str, Any], str]]) -> dict[str, Any]:
    return {
        "type": "object",
        "properties": {key: {**typ, "description": text} for key, (typ, text) in fields.items()},
        "required": list(fields),
        "additionalProperties": False,
    }


def cue_fidelity_schema() -> dict[str, Any]:
    """Return the JSON Schema (draft 2020-12) of the cue-fidelity metrics dict.

    Returns
    -------
    dict
        A fresh schema on every call.
    """
    axes = {
        "type": "object",
        "description": "per-axis metrics; specific-force axes compare the change from trim",
        "properties": {
            **{axis: {**_object(axis_fields("mps2")),
                      "description": f"specific force along body {axis}"}
               for axis in LINEAR_AXES},
            **{axis: {**_object(axis_fields("radps")), "description": f"{axis} rate"}
               for axis in ANGULAR_AXES},
        },
        "required": list(AXES),
        "additionalProperties": False,
    }
    schema = _object(header_fields())
    schema["properties"]["axes"] = axes
    schema["properties"]["overall"] = {**_object(overall_fields()),
                                       "description": "metrics over all axes"}
    schema["required"] += ["axes", "overall"]
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "pilsim cue-fidelity metrics",
        **schema,
    }
