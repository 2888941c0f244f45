"""Result.plot(): the recorded columns against time with matplotlib, PNG and SVG on request."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fsic_cosim as fc
from conftest import write_system


def test_a_result_plots_its_columns(tmp_path: Path):
    r = fc.load(write_system(tmp_path / "s", stop=0.5)).run()
    fig = r.plot()
    assert len(fig.axes) == len(r.columns)
    first = fig.axes[0].lines[0]
    assert np.array_equal(first.get_xdata(), r.time)
    assert np.array_equal(first.get_ydata(), np.asarray(r[r.columns[0]], dtype=float))
    fig = r.plot(["plant.theta"], path=tmp_path / "theta")
    assert len(fig.axes) == 1 and fig.axes[0].get_ylabel() == "plant.theta"
    assert (tmp_path / "theta.png").read_bytes().startswith(b"\x89PNG")
    assert "<svg" in (tmp_path / "theta.svg").read_text()


def test_a_column_not_recorded_is_named(tmp_path: Path):
    r = fc.load(write_system(tmp_path / "s", stop=0.1)).run()
    with pytest.raises(fc.UsageError, match='"plant.nope" was not recorded'):
        r.plot(["plant.nope"])
