"""fsic's analysis against FSIC-MATH section 4's oracle values, to their printed digits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fsic_cosim import UsageError, analysis

F = [0.1, 0.4, 0.7, 1.0, 2.0]
NONE, CONVENTIONAL, FSIC, FSPAC = ({"q_mode": m} for m in range(4))


def printed(value: float, text: str) -> bool:
    """Whether `value` rounds to `text` at the digits printed."""
    digits = len(text.split(".")[1]) if "." in text else 0
    return f"{value:.{digits}f}" == text


@pytest.mark.parametrize(
    ("kind", "params", "row"),
    [
        ("sensitivity_fb", FSIC, "0.0128 0.0420 0.0594 0.0734 0.1199"),
        ("sensitivity", CONVENTIONAL, "0.0004 0.0055 0.0135 0.0232 0.0665"),
        ("sensitivity", FSIC, "0.0048 0.0544 0.1082 0.1515 0.2559"),
        ("complementary", FSIC, "1.0046 1.0307 1.0247 1.0043 0.9324"),
        ("compliance", NONE, "0.3257 0.2516 0.1831 0.1392 0.0744"),
        ("compliance", CONVENTIONAL, "0.01085 0.03325 0.04160 0.04403 0.04125"),
        ("compliance", FSIC, "0.1213 0.3263 0.3333 0.2872 0.1587"),
        ("compliance", FSPAC, "0.6476 0.4594 0.2821 0.1705 0.0315"),
    ],
)
def test_magnitudes(kind: str, params: dict[str, int], row: str) -> None:
    values = np.abs(analysis.response(kind, F, params))  # type: ignore[arg-type]
    for v, text in zip(values, row.split()):
        assert printed(float(v), text), (kind, params, float(v), text)


def test_q_filter_with_phase() -> None:
    q = analysis.response("q", F, FSIC)
    expected = [(1.009, -21.3), (1.102, -76.0), (1.185, -112.6), (1.216, -136.9), (1.133, 179.6)]
    for v, (mag, deg) in zip(q, expected):
        assert printed(abs(v), f"{mag:.3f}") and printed(math.degrees(np.angle(v)), f"{deg:.1f}")


def test_named_functions_and_scalars() -> None:
    assert analysis.compliance(0.4, FSIC) == analysis.response("compliance", [0.4], FSIC)[0]
    assert analysis.S(0.4, FSIC) == analysis.response("sensitivity", 0.4, FSIC)
    assert analysis.T(0.4, FSIC, feedback_only=True) == analysis.response("complementary_fb", 0.4, FSIC)
    sampled = analysis.compliance(0.4, FSIC, loop="gauss-seidel")
    assert isinstance(sampled, complex) and abs(sampled - analysis.compliance(0.4, FSIC)) < 1e-2
    assert analysis.controller_params({"Kp": 4})["Kp"] == 4.0
    with pytest.raises(UsageError, match="no controller parameter"):
        analysis.compliance(0.4, {"kp": 3.0})
    with pytest.raises(UsageError, match="q_mode"):
        analysis.compliance(0.4, {"q_mode": 7})
    with pytest.raises(UsageError, match="below Nyquist"):
        analysis.compliance(600.0, loop="jacobi")


def test_hinf_norms() -> None:
    value, f = analysis.hinf_norm("complementary", 1e-3, 1e2, FSIC)
    assert printed(value, "1.032") and printed(f, "0.48")
    value, f = analysis.hinf_norm("complementary", 1e-3, 1e2, CONVENTIONAL)
    assert printed(value, "1.061") and printed(f, "4.19")


def test_a_band_upside_down_names_both_ends() -> None:
    with pytest.raises(UsageError, match=r"f_min = 100 Hz must be below f_max = 0\.001 Hz"):
        analysis.hinf_norm("compliance", 100.0, 0.001)
    with pytest.raises(UsageError, match="frequency 0 Hz must be positive"):
        analysis.hinf_norm("compliance", 0.0, 1.0)


def test_stability_boundaries() -> None:
    rng = analysis.stability_range
    assert rng(NONE) == (None, None)
    lo, hi = rng(CONVENTIONAL)
    assert lo is None and hi is not None and printed(hi, "56.2")
    assert printed(rng(FSIC)[1] or 0.0, "34.57")
    for criterion, rows in {
        "gauss-seidel": [(NONE, "0.0514", None), (CONVENTIONAL, "0.0607", "54.77"), (FSIC, "0.0383", "34.46")],
        "jacobi": [(NONE, "0.1294", None), (CONVENTIONAL, "0.1529", "53.72"), (FSIC, "0.0972", "34.25")],
        "small-gain": [(NONE, "0.46", None), (CONVENTIONAL, "0.50", "17.5"), (FSIC, "0.41", "34.57")],
    }.items():
        for params, lower, upper in rows:
            got = rng(params, criterion=criterion)  # type: ignore[arg-type]
            assert got[0] is not None and printed(got[0], lower), (criterion, params, got)
            if upper is None:
                assert got[1] is None, (criterion, params, got)
            else:
                assert got[1] is not None and printed(got[1], upper), (criterion, params, got)
