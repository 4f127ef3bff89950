"""The re-spread after a loss (``MclConfig.loss_respread``): a tracking filter that injects at
least that share of its particles at one resampling (as after a kidnapping) re-spreads
``global_respread``'s share of its injections about the belief until the next reset; below
the share, and with the option off, its draws are those without it, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_global_respread import TRUE, _collapsed, _mcl, _stand

from mobrob_gym.config import from_mapping
from mobrob_gym.localisation import LocaliserConfig, MclConfig
from mobrob_gym.localisation.realism import localiser_realism

SPREAD = np.array([0.05, 0.05, 0.02])  # a tracking start's spread [m, m, rad]


def _lost_tracker(room, scanner, model, loss: float, log_slow: float):
    """A tracking start whose cloud sits 0.23 m off the truth (what a kidnapping's
    recovery leaves), with augmented MCL's long-term average ``log_slow`` set so that the
    scan at the truth fits worse: it injects."""
    loc = _mcl(room, scanner, model, 0.25, loss_respread=loss)
    loc.reset(TRUE, SPREAD)
    rng = np.random.default_rng(7)
    loc.load_belief(_collapsed(rng, 300))
    loc._log_slow = log_slow
    return loc, rng


def test_a_lost_tracker_re_spreads_and_its_ellipse_covers_the_truth(
    room, scanner, diff_model
) -> None:
    """Far below its reference (``log_slow`` 1.0 against the cluster's fit of about -0.09:
    two thirds of the particles injected a step), the tracker with ``loss_respread`` 0.3
    latches the re-spread and walks onto the truth, its ellipse covering it; without it the
    injection is all map-wide and the estimate stays off."""
    runs = {}
    for loss in (0.0, 0.3):
        loc, rng = _lost_tracker(room, scanner, diff_model, loss, log_slow=1.0)
        inside, errors = _stand(loc, scanner, rng, 40)
        runs[loss] = (inside, errors, loc._respreading)
    inside, errors, latched = runs[0.0]
    assert not latched and errors[-10:].mean() > 0.1
    inside, errors, latched = runs[0.3]
    assert latched and errors[-10:].mean() < 0.05 and inside[20:].mean() >= 0.85


def test_below_the_share_the_tracker_draws_as_without_the_option(room, scanner, diff_model) -> None:
    """A small fit deficit (injection below the share, as in v1 tracking: at most 0.19 of
    the particles at a time): the draws with ``loss_respread`` 0.9 are those with 0, bit for
    bit, and the latch stays off; a reset clears a latch."""
    out = []
    for loss in (0.0, 0.9):
        loc, rng = _lost_tracker(room, scanner, diff_model, loss, log_slow=-0.049)
        _, errors = _stand(loc, scanner, rng, 25)
        assert not loc._respreading and loc.total_injected > 0
        out.append((errors, loc.particles.copy(), loc.weights.copy(), loc.total_injected))
    (e0, p0, w0, n0), (e1, p1, w1, n1) = out
    assert n0 == n1
    np.testing.assert_array_equal(e0, e1)
    np.testing.assert_array_equal(p0, p1)
    np.testing.assert_array_equal(w0, w1)
    loc, rng = _lost_tracker(room, scanner, diff_model, 0.3, log_slow=1.0)
    _stand(loc, scanner, rng, 3)
    assert loc._respreading
    loc.reset(TRUE, SPREAD)
    assert not loc._respreading


def test_loss_respread_is_validated_and_on_in_the_realistic_presets_only() -> None:
    for bad in (-0.1, 1.5, math.nan):
        with pytest.raises(ValueError, match="loss_respread"):
            from_mapping(LocaliserConfig, {"mcl": {"loss_respread": bad, "global_respread": 0.25}})
    with pytest.raises(ValueError, match="global_respread"):  # nothing to re-spread with
        from_mapping(LocaliserConfig, {"mcl": {"loss_respread": 0.3}})
    assert MclConfig().loss_respread == 0.0
    for vehicle in ("differential", "ackermann", "tricycle_front", "tricycle_rear"):
        assert localiser_realism("ideal", vehicle).get("mcl", {}).get("loss_respread", 0.0) == 0.0
        for preset in ("realistic", "harsh"):
            mcl = from_mapping(LocaliserConfig, localiser_realism(preset, vehicle)).mcl
            assert mcl.loss_respread == 0.3 and mcl.global_respread > 0.0  # a valid pair
