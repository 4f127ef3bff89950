"""Sweep files: parsing, checks with the fix in the message, the search space; --help."""

from __future__ import annotations

import pytest

from agents.cli import main
from agents.errors import UsageError
from agents.suite import repo_root
from agents.sweep import load_sweep, score_of, set_dotted, start_points

SWEEPS = sorted((repo_root() / "configs" / "sweep").glob("*.yaml"))


@pytest.mark.parametrize("path", SWEEPS, ids=[p.stem for p in SWEEPS])
def test_shipped_sweeps_load_and_give_a_search_space(path):
    pytest.importorskip("ray")
    from agents.sweep import param_space

    sweep = load_sweep(path)
    space = param_space(sweep)
    assert set(space) == set(sweep.space)


def test_shipped_ppo_sweeps_give_valid_trial_configs():
    from agents.ray_sweep import ppo_trial_config

    for path in SWEEPS:
        sweep = load_sweep(path)
        if sweep.kind == "ppo":
            config = ppo_trial_config(sweep, {})
            assert config.eval_freq > 0 and "validation" in config.eval_suite


def _write(tmp_path, text):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("kind: ppo\nspace: {a: 1}\n", "needs base"),
        ("kind: baseline\ncontroller: pdi\nspace: {a: 1}\n", "did you mean 'pid'"),
        ("kind: baseline\ncontroller: pid\nspace: {kp: {unifrm: [0, 1]}}\n", "space.kp"),
        ("kind: baseline\ncontroller: pid\nspace: {kp: {grid: [1, 2]}}\n", "algorithm: grid"),
        ("kind: baseline\ncontroller: pid\nspace: {kp: {loguniform: [0, 1]}}\n", "0 < lo"),
        ("kind: baseline\ncontroller: pid\nspace: {kp: 1}\nsearch: {algo: grid}\n", "algorithm"),
        ("kind: baseline\ncontroller: pid\nspace: {kp: 1}\nscore: {succes_rate: 1}\n", "success"),
        ("kind: baseline\ncontroller: pid\nspace: {}\n", "space"),
        (
            "kind: baseline\ncontroller: pid\nspace: {kp: 1}\nsearch: {start_from: tuned}\n",
            "start_from",
        ),
        ("kind: ppo\nbase: x.yaml\nspace: {a: 1}\nsearch: {start_from: untuned}\n", "start_from"),
    ],
)
def test_bad_sweep_files_name_the_key_and_the_fix(tmp_path, text, message):
    with pytest.raises(UsageError, match=message):
        load_sweep(_write(tmp_path, text))


def test_set_dotted_and_score():
    data = {"env_kwargs": {"track": "random"}}
    set_dotted(data, "env_kwargs.reward.w_progress", 5.0)
    assert data == {"env_kwargs": {"track": "random", "reward": {"w_progress": 5.0}}}
    assert score_of({"success_rate": 0.5, "cross_track_rms": 0.2}, {"success_rate": 1.0,
                    "cross_track_rms": -0.1}) == pytest.approx(0.48)  # fmt: skip
    assert score_of({"success_rate": float("nan")}, {"success_rate": 1.0}) == float("-inf")


@pytest.mark.parametrize("command", ["sweep", "train", "eval", "compare"])
def test_help_of_the_ray_commands(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "--ray-address" in out and "(default:" in out


def test_shipped_baseline_sweeps_cover_every_tunable_baseline_on_v1():
    from baselines import CONTROLLER_NAMES, default_params

    v1 = {
        load_sweep(p).controller: load_sweep(p)
        for p in SWEEPS
        if p.stem.startswith("baselines_v1_")
    }
    assert set(v1) == set(CONTROLLER_NAMES)
    budgets = {(s.num_samples, s.max_concurrent, s.suite, s.env_id) for s in v1.values()}
    assert len(budgets) == 1  # the same budget for every baseline
    for name, sweep in v1.items():
        assert sweep.env_id.endswith("-v1") and "validation" in sweep.suite
        params = default_params(name, "differential")
        for key in sweep.space:  # every tuned key is a parameter of the controller
            assert hasattr(params, key), (name, key)


def test_baseline_best_is_picked_among_trials_that_ran_every_cell(tmp_path):
    from agents.ray_sweep import _write_best

    sweep = load_sweep(repo_root() / "configs" / "sweep" / "baselines_v1_pid.yaml")
    rows = [  # a trial stopped by ASHA after one track scores higher on its 3 episodes
        {"trial_id": "a", "status": "ok", "score": 0.9, "reports": 1, "param/kp": 1.0},
        {"trial_id": "b", "status": "ok", "score": 0.5, "reports": 2, "param/kp": 2.0},
        {"trial_id": "c", "status": "ok", "score": 0.4, "reports": 2, "param/kp": 3.0},
        {"trial_id": "d", "status": "error", "score": 1.0, "reports": 2, "param/kp": 4.0},
    ]
    path = _write_best(sweep, rows, "differential", tmp_path)
    text = path.read_text()
    assert text.startswith("# Best trial b ")
    import yaml

    assert yaml.safe_load(text)["pid"]["kp"] == 2.0


def test_a_baseline_search_starts_from_the_hand_set_parameters(tmp_path):
    """search.start_from: untuned: the first point is the :untuned parameters (clipped into
    the space), and the Tune searcher gets it as its first point to evaluate."""
    from agents.ray_sweep import _tuner
    from baselines.registry import default_params

    text = (
        "kind: baseline\ncontroller: pid\nvehicles: [ackermann]\n"
        "space: {kp: {uniform: [3.0, 8.0]}, lookahead: {uniform: [0.1, 2.0]}, kd: 0.1}\n"
        "search: {algorithm: optuna, num_samples: 2, start_from: untuned}\n"
    )
    sweep = load_sweep(_write(tmp_path, text))
    hand = default_params("pid:untuned", "ackermann")
    assert hand.kp < 3.0  # so the clipping is exercised
    (point,) = start_points(sweep, "ackermann")
    assert point == {"kp": 3.0, "lookahead": hand.lookahead}
    assert start_points(load_sweep(_write(tmp_path, text.replace(", start_from: untuned", ""))),
                        "ackermann") == []  # fmt: skip
    tuner = _tuner(sweep, "ackermann", tmp_path, "tune_ackermann")
    assert tuner._local_tuner._tune_config.search_alg._points_to_evaluate == [point]
