"""Sensor figure script and report module run headless into a temporary folder."""

import numpy as np
import pytest
import sensor_figures

from mfi_sensors import report
from mfi_sensors.figures import plot_sensors
from mfi_sensors.synthetic import flapping_maneuver

pytestmark = pytest.mark.core


def test_plot_sensors_writes_png(tmp_path):
    R, om, _ = flapping_maneuver(n_wingbeats=4, steps_per_wingbeat=100)
    path = plot_sensors(R, om, tmp_path)
    assert path.exists() and path.stat().st_size > 10_000


def test_run_synthetic(tmp_path):
    res = sensor_figures.run(tmp_path, n_wingbeats=3, source='synthetic')
    assert res['source'] == 'synthetic' and res['path'].exists()


def test_report_compass_errors_follow_sin():
    res = report.run(steps_per_wingbeat=60)
    for deg, (est, err) in res['compass_deg'].items():
        assert est == pytest.approx(np.rad2deg(np.sin(np.deg2rad(deg))), rel=1e-12)
        assert err == pytest.approx(est - deg)
    k = res['prop1']
    assert 0.0 < k.k_min < k.k_o < k.k_max
    assert 'k_min' in report.format_report(res)
