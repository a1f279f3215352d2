"""Writers: JSON/CSV round trips with the documented columns; PNG and HTML Bode plots."""

from __future__ import annotations

import base64
import csv
import io
import json
import re

import numpy as np
import pytest

from pilsim.ident import (
    CSV_COLUMNS,
    AgardPlan,
    DescribingFunction,
    IdentificationError,
    SecondOrderDelayModel,
    generate_excitation,
    identify,
    read_describing_functions_json,
    write_describing_functions_csv,
    write_describing_functions_json,
)
from pilsim.ident.drive_fit import fit_drive_logic
from pilsim.ident.plots import write_bode_html, write_bode_png
from pilsim.platform.dynamics import ResponseKind

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def channels():
    ex = generate_excitation(AgardPlan(), 0.1, sample_rate_hz=60.0)
    surge = SecondOrderDelayModel(natural_frequency_hz=0.9, damping=0.3, delay_s=3 / 60)
    heave = SecondOrderDelayModel(natural_frequency_hz=2.0, damping=0.7, delay_s=2 / 60)
    rng = np.random.default_rng(1)

    def platform(model):
        return lambda u: model.simulate(u, sample_rate_hz=60.0) + 1e-4 * rng.standard_normal(u.size)

    dfs = {"surge": identify(platform(surge), ex), "heave": identify(platform(heave), ex)}
    # An analytic reference without noise ratios exercises the NaN -> null path.
    dfs["reference"] = DescribingFunction.from_response(dfs["surge"].frequency_hz,
                                                        surge.frequency_response(dfs["surge"].frequency_hz))
    return dfs


@pytest.fixture(scope="module")
def fits(channels):
    # The drive-logic fit of the plain second-order responses (no feed-forward, delay held).
    return {name: fit_drive_logic(channels[name], kind=ResponseKind.POSE, sample_rate_hz=60.0,
                                  delay_s=delay, delay_removed=False)
            for name, delay in (("surge", 3 / 60), ("heave", 2 / 60))}


def test_json_round_trip_with_fits_and_metadata(channels, fits):
    buf = io.StringIO()
    write_describing_functions_json(buf, channels, fits=fits, metadata={"test": "platform alone"})
    doc = json.loads(buf.getvalue())  # strict JSON: no NaN tokens
    assert doc["format"] == "pilsim.ident.describing_functions" and doc["version"] == 1
    assert doc["metadata"] == {"test": "platform alone"}
    surge = doc["channels"]["surge"]
    assert set(surge) == set(CSV_COLUMNS[1:])
    assert len(surge["frequency_hz"]) == 10
    assert doc["channels"]["reference"]["noise_ratio"] == [None] * 10
    fit = doc["fits"]["surge"]
    assert fit["model"] == "drive_logic"
    assert fit["platform_config"]["natural_frequency_hz"] == fits["surge"].model.natural_frequency_hz
    assert fit["platform_config"]["command_delay_ms"] == pytest.approx(50.0, rel=1e-12)
    assert fit["standard_error"]["damping"] >= 0.0
    back = read_describing_functions_json(io.StringIO(buf.getvalue()))
    for name, df in channels.items():
        np.testing.assert_allclose(back[name].response, df.response, rtol=1e-15)
        np.testing.assert_allclose(back[name].phase_deg, df.phase_deg, rtol=1e-12)
        np.testing.assert_array_equal(np.isnan(back[name].noise_ratio), np.isnan(df.noise_ratio))


def test_json_reader_refuses_other_documents():
    with pytest.raises(IdentificationError, match="not a pilsim.ident.describing_functions"):
        read_describing_functions_json(io.StringIO('{"format": "something else"}'))


def test_csv_has_the_documented_columns_and_values(channels):
    buf = io.StringIO()
    write_describing_functions_csv(buf, channels)
    rows = list(csv.DictReader(io.StringIO(buf.getvalue())))
    assert tuple(rows[0].keys()) == CSV_COLUMNS
    assert CSV_COLUMNS[:6] == ("channel", "frequency_hz", "magnitude", "magnitude_db", "phase_deg",
                               "noise_ratio")
    assert len(rows) == 30
    heave = [r for r in rows if r["channel"] == "heave"]
    df = channels["heave"]
    np.testing.assert_allclose([float(r["magnitude_db"]) for r in heave], df.magnitude_db,
                               rtol=1e-15)
    np.testing.assert_allclose([float(r["phase_deg"]) for r in heave], df.phase_deg, rtol=1e-15)
    np.testing.assert_allclose([float(r["noise_ratio"]) for r in heave], df.noise_ratio, rtol=1e-15)
    assert all(r["noise_ratio"] == "" for r in rows if r["channel"] == "reference")


@pytest.mark.slow
def test_png_and_html_are_non_trivial(channels, fits):
    png = io.BytesIO()
    write_bode_png(png, channels, fits=fits, title="platform describing functions")
    data = png.getvalue()
    assert data.startswith(PNG_SIGNATURE)
    assert len(data) > 10_000
    page = io.StringIO()
    write_bode_html(page, channels, fits=fits, title="Platform <alone>")
    text = page.getvalue()
    assert text.startswith("<!DOCTYPE html>") and "Platform &lt;alone&gt;" in text
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(images) == 3
    for b64 in images:
        raw = base64.b64decode(b64)
        assert raw.startswith(PNG_SIGNATURE) and len(raw) > 10_000
    assert text.count("<table>") == 3 + 2  # one per channel, one per fit
    assert "drive-logic fit" in text
