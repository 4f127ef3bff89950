"""Smoke tests of benchmarks/bench_localisation.py: its functions on one seed, short runs."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repo root: `benchmarks`

from benchmarks import bench_localisation as bl

SHORT = bl.Horizons(
    tracking=6.0,
    global_deadline=2.0,
    kidnap_time=3.0,
    recovery=8.0,
    ekf=6.0,
    dropout=(2.0, 4.0),
    settle=1.0,
)


def test_settle_time_is_the_start_of_the_last_good_stretch():
    t = np.arange(10) * 1.0
    err = np.array([1.0, 0.1, 0.1, 1.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1])
    assert bl.settle_time(t, err, 0.0, 20.0) == pytest.approx(4.0)
    assert bl.settle_time(t, err, 2.0, 20.0) == pytest.approx(2.0)  # relative to t_from
    assert bl.settle_time(t, err, 0.0, 3.0) is None  # settles too late
    assert bl.settle_time(t, np.full(10, 0.05), 5.0, 1.0) == 0.0
    assert bl.settle_time(t, np.r_[np.zeros(9), 1.0], 0.0, 20.0) is None  # bad at the end


def test_side_by_side_feeds_the_same_stream():
    # dead reckoning as the env's own localiser and as an extra beside MCL: the same numbers,
    # so the extra sees the env's increments, and the physics does not depend on the localiser
    alone = bl.run_episode(bl._base(localiser="odometry"), 3, 3.0)
    beside = bl.run_episode(bl._base(), 3, 3.0, {"dr": {"name": "odometry"}})
    np.testing.assert_array_equal(alone.true, beside.true)
    np.testing.assert_allclose(alone.est["primary"], beside.est["dr"], atol=1e-12)
    assert not np.allclose(beside.est["primary"], beside.est["dr"])


def test_tracking_structure_and_accuracy():
    res = bl.measure_tracking("ackermann", [0], SHORT)
    assert res["vehicle"] == "ackermann"
    assert res["marks"] == pytest.approx((1.0, 3.0, 6.0))
    (run,) = res["runs"]
    assert 0.0 < run["mcl_rmse"] < bl.RMSE_TARGET
    assert 0.0 < run["mcl_heading_rmse_deg"] < bl.HEADING_TARGET
    assert len(run["mcl_at"]) == len(run["dr_at"]) == 3
    assert run["dr_max"] >= max(run["dr_at"])
    table = bl.table_tracking([res]).splitlines()
    assert len(table) == 3 and table[2].startswith("| ackermann | ")


def test_mcl_recovers_from_a_kidnapping_and_dead_reckoning_does_not():
    kw = bl._base(map="rooms", scenario={"kidnap_time": SHORT.kidnap_time})
    tr = bl.run_episode(kw, 0, 12.0, {"dr": {"name": "odometry"}})
    mcl, dr = tr.pos_error("primary"), tr.pos_error("dr")
    before = tr.t < SHORT.kidnap_time
    assert mcl[before].max() < 0.1
    assert dr[-1] > 1.0  # teleported: dead reckoning never notices
    assert mcl[-1] < bl.THRESHOLD < dr[-1]
    res = bl.measure_kidnap([0], SHORT)
    (run,) = res["runs"]
    assert run["jump"] > 1.0 and run["kidnap_t"] == pytest.approx(SHORT.kidnap_time, abs=0.06)
    assert run["augmented_recover"] is not None
    assert "| augmented |" in bl.table_kidnap(res, SHORT.recovery)


def test_global_and_ekf_structure():
    g = bl.measure_global("symmetric", [0], SHORT, use_compass=False)
    (run,) = g["runs"]
    assert run["end"] in ("true", "mirror", "lost") and run["final_error"] >= 0.0
    assert g["mcl"] == "N=300"
    assert len(bl.table_global([g], SHORT.global_deadline).splitlines()) == 3
    nominal, dropout = bl.measure_ekf([0], SHORT), bl.measure_ekf([0], SHORT, dropout=True)
    assert dropout["dropout"] == (2.0, 4.0)
    for res in (nominal, dropout):
        (run,) = res["runs"]
        assert 0.0 < run["ekf_rmse"] < 0.5  # well below the GPS's 0.5 m per axis
    assert len(bl.table_ekf(nominal, dropout).splitlines()) == 2 + 2 * len(bl.EKF_NAMES)


def test_help_and_bad_seed_count(capsys):
    with pytest.raises(SystemExit) as ok:
        bl.main(["--help"])
    assert ok.value.code == 0 and "--quick" in capsys.readouterr().out
    with pytest.raises(SystemExit) as bad:
        bl.main(["--seeds", "0"])
    assert bad.value.code != 0


def test_wheel_base_error_makes_dead_reckoning_drift():
    # calibrated wheels: the wheel-base error in the model is the only odometry error
    kw = bl._base(vehicle={"kind": "differential", "wheel_radius_error": 0.0})
    dead = {"dr": {"name": "odometry"}}
    exact = bl.run_episode(kw, 0, 10.0, dead)
    wrong = bl.run_episode(kw, 0, 10.0, dead, wheel_base_error=0.05)
    np.testing.assert_array_equal(exact.true, wrong.true)  # the physics is unchanged
    assert wrong.pos_error("dr")[-1] > 2.0 * exact.pos_error("dr")[-1]
    assert wrong.pos_error("primary")[-1] < bl.THRESHOLD  # MCL corrects the model error
    with pytest.raises(ValueError, match="differential"):
        bl.run_episode(bl._base(vehicle="ackermann"), 0, 1.0, wheel_base_error=0.05)


def test_v1_side_by_side_keeps_the_preset_and_the_gyro():
    # on v1 an extra localiser gets the env's localiser config (the realistic preset: the gyro
    # in the prediction) and the localiser's map: dead reckoning beside MCL equals the env's
    # own dead reckoning, and differs from one that ignores the gyro
    alone = bl.run_episode(bl._base(localiser="odometry"), 1, 3.0, env_id=bl.V1_ENV_ID)
    beside = bl.run_episode(bl._base(), 1, 3.0, {"dr": {"name": "odometry"},
                            "nogyro": {"name": "odometry", "use_gyro": False}},
                            env_id=bl.V1_ENV_ID)  # fmt: skip
    np.testing.assert_array_equal(alone.true, beside.true)
    np.testing.assert_allclose(alone.est["primary"], beside.est["dr"], atol=1e-12)
    assert not np.allclose(beside.est["dr"], beside.est["nogyro"])


def test_v1_global_and_kidnap_structure():
    rep = bl.run_v1([0], SHORT, log=lambda s: None)
    g, before, known = rep.global_  # the preset, without the re-spread, the known start
    assert g["map"] == "rooms" and len(g["runs"]) == 1
    assert "global_respread=0.25" in g["mcl"] and "global_respread=0.0" in before["mcl"]
    assert (g["mode"], before["mode"], known["mode"]) == ("global", "global", "tracking")
    (ref,) = known["runs"]  # a known start: converged at once, its steps counted from there
    assert ref["t_converge"] is not None and ref["t_converge"] < 0.5
    assert 0 < ref["inside_after"] <= ref["n_after"]
    (run,) = rep.kidnap["runs"]
    assert run["jump"] > 1.0 and run["augmented_before"] < 0.3  # tracking before the kidnap
    (extra,) = rep.kidnap["extras"]  # the preset without the re-spread after a loss, beside it
    assert extra == "loss_respread=0" and run[f"{extra}_before"] < 0.3
    assert 0 <= run[f"{extra}_inside_after"] <= run[f"{extra}_n_after"]
    text = bl.markdown_v1(rep)
    assert "v1 world" in text and "| augmented |" in text and "| rooms |" in text
    assert f"| {extra} |" in text
