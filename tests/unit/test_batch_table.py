"""The key metrics of results.csv: which flattened names are kept, and in which column order."""

from __future__ import annotations

import fnmatch

from pilsim.batch.table import KEY_METRICS, key_metrics


def _by_patterns(metrics: dict) -> dict:
    # The rule written out plainly: pattern by pattern, each key the first time one matches it.
    from pilsim.batch.table import flatten

    flat = flatten({k: v for k, v in metrics.items() if k not in ("batch", "traceback")})
    out = {}
    for pattern in KEY_METRICS:
        for key, value in flat.items():
            if key not in out and fnmatch.fnmatchcase(key, pattern):
                out[key] = value
    return out


METRICS = {
    "cue_fidelity": {
        "axes": {
            "roll": {"correlation": 0.9, "rms_error_radps": 0.1, "gain": 1.2, "false_cue_duration_s": 0.5},
            "sway": {"missing_cue_duration_s": 1.5, "rms_error_mps2": 0.3, "correlation": 0.8},
        },
        "overall": {"score": 0.7, "worst": "roll"},
    },
    "frames": 4800,
    "envelope": {"max_usage": 0.67, "dof": {"x": {"max_excursion_usage": 0.2, "rate_usage": 0.1}},
                 "actuators": {"a1": {"max_stroke_usage": 0.4}}, "within_recommendation": True},
    "task": {"rms": 1.0, "lags_s": [0.1, 0.2]},
    "batch": {"run_id": "r0", "elapsed_s": 1.0},
    "traceback": "...",
    "sim_time_s": 40.0,
    "tilt": {"pitch": {"max_tilt_rate_degps": 2.0, "other": 1}},
    "unlisted": {"x": 1},
}


def test_key_metrics_keeps_the_pattern_order_and_each_key_once():
    got = key_metrics(METRICS)
    assert list(got.items()) == list(_by_patterns(METRICS).items())
    # Spot checks that would fail if the rule itself changed.
    names = list(got)
    assert names[:2] == ["frames", "sim_time_s"]
    assert names.index("task.lags_s[1]") < names.index("envelope.max_usage") < names.index("cue_fidelity.overall.score")
    assert "envelope.dof.x.rate_usage" not in got and "unlisted.x" not in got and "batch.run_id" not in got
    assert names.index("cue_fidelity.axes.roll.rms_error_radps") < names.index("cue_fidelity.axes.sway.rms_error_mps2")
    assert names.index("cue_fidelity.axes.sway.rms_error_mps2") < names.index("cue_fidelity.axes.roll.correlation")
