"""The decoupled tire's error from the sensor noise, first order against Monte Carlo, and the
inverse against the direct formulation on the one-DOF interface."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from studies import load_study

import fbs
from fbs.uncertainty import FRFUncertainty


def _point(f, m, k, c):
    w = 2 * np.pi * f
    return fbs.FRF(f, (1.0 / (k - m * w**2 + 1j * c * w))[:, None, None], ["hub:z"], ["hub:z"])


def test_the_decoupled_tires_first_order_error_is_its_monte_carlo_and_inverse_needs_more():
    """A tire and a suspension as single DOFs at hub z, coupled, each FRF with a 1 % error: the
    decoupled tire's first-order error is its Monte Carlo's; inverse coupling, which needs the
    suspension's internal DOFs measured on the car, is said to be impossible on this interface."""
    study = load_study("seed/suspension_known.py")
    f = np.linspace(20.0, 60.0, 81)
    tire, suspension = _point(f, 0.8, 6e4, 15.0), _point(f, 0.3, 3e3, 5.0)
    car = fbs.couple(tire, suspension, interface=["hub:z"])
    bench = SimpleNamespace(
        uncertainty={
            name: FRFUncertainty((0.01 * np.abs(frf.H)) ** 2, np.zeros(frf.H.shape, complex))
            for name, frf in (("assembled_stock", car), ("suspension_stinger_stock", suspension))
        }
    )
    cases = {"assembled_stock": car, "suspension_stinger_stock": suspension}
    u = study.decoupled_uncertainty(bench, cases, f, samples=1500)
    assert u["input_relative_std_median"] == pytest.approx(0.01 * np.sqrt(2), rel=1e-9)
    assert u["amplification_monte_carlo_dual"] == pytest.approx(
        u["amplification_first_order_dual"], rel=0.1
    )
    assert (
        u["inverse_over_direct"] is None and "internal residual DOFs" in u["inverse_not_possible"]
    )
    assert u["amplification_first_order_dual"] > 1.0  # decoupling amplifies the inputs' error
    assert study.decoupled_uncertainty(SimpleNamespace(uncertainty={}), cases, f) is None


def test_the_formulations_error_amplification_with_the_sprung_mass_as_internal_dof():
    """suspension_known's comparison: inverse coupling (the sprung mass its internal DOF) and
    direct decoupling (on the interface, and extended by the sprung mass) of the linear twin,
    each input entry given the same random error. Direct decoupling on the interface alone
    amplifies as its first-order propagation says, and inverse coupling amplifies most (the
    direction of the seed's cited claim)."""
    import rig
    from fbs.uncertainty import MagnitudePhaseNoise, decouple_with_uncertainty

    study = load_study("seed/suspension_known.py")
    e = study.error_amplification_with_an_internal_dof(samples=400)
    f = np.arange(study.UNCERTAINTY_BAND_HZ[0], study.UNCERTAINTY_BAND_HZ[1] + 1e-9, 0.5)
    hub = ["hub:z"]
    A = rig.linear_frf(
        rig.build("assembled", excitation="virtual", friction=False),
        inputs=hub,
        outputs=hub,
        frequency_hz=f,
    )
    S = rig.linear_frf(
        rig.build("suspension_only", support="dead_load", friction=False),
        inputs=hub,
        outputs=hub,
        frequency_hz=f,
    )
    noise = MagnitudePhaseNoise(
        study.COMPARISON_MAGNITUDE_ERROR_REL, study.COMPARISON_PHASE_ERROR_DEG
    )
    tire, u = decouple_with_uncertainty(A, S, noise, noise, interface=hub)
    input_error = np.hypot(
        study.COMPARISON_MAGNITUDE_ERROR_REL, np.radians(study.COMPARISON_PHASE_ERROR_DEG)
    )
    first_order = np.median(u.std[:, 0, 0] / np.abs(tire.H[:, 0, 0])) / input_error
    assert e["direct_interface_only"]["amplification"] == pytest.approx(first_order, rel=0.1)
    assert e["inverse"]["amplification"] > e["direct_extended"]["amplification"]
    assert e["inverse_over_direct_extended"] > 1.0
    for name in ("direct_extended", "direct_interface_only"):
        ratio = e[f"inverse_over_{name}"]
        assert (e[f"seed_claim_{name}"] == "confirmed") == (5.0 <= ratio <= 10.0)
