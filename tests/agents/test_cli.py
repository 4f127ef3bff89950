"""The mobrob CLI: --help everywhere, and one-line errors with exit code 2."""

from __future__ import annotations

import pytest

from agents.cli import main
from agents.suite import repo_root

SUITE = str(repo_root() / "configs" / "benchmark" / "tiny.yaml")
SUITE_V0 = str(repo_root() / "configs" / "benchmark" / "tiny_v0.yaml")  # the tiny run is v0


@pytest.mark.parametrize("command", ["train", "eval", "compare", "bench", "video"])
def test_help_shows_defaults(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    assert "(default:" in capsys.readouterr().out


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err
    return err


def test_missing_model_file_is_a_clear_error(capsys, tmp_path):
    rc = main(["eval", "--agent", str(tmp_path / "nope.zip"), "--suite", SUITE])
    assert rc == 2
    assert "not found" in _one_line_error(capsys)


def test_missing_suite_and_config_are_clear_errors(capsys, tmp_path):
    assert main(["eval", "--agent", "pid", "--suite", str(tmp_path / "x.yaml")]) == 2
    assert "suite not found" in _one_line_error(capsys)
    assert main(["train", "--config", str(tmp_path / "x.yaml"), "--runs-dir", str(tmp_path)]) == 2
    assert "not found" in _one_line_error(capsys)


def test_unknown_agent_names_the_closest(capsys):
    assert main(["eval", "--agent", "pdi", "--suite", SUITE]) == 2
    assert "did you mean 'pid'" in _one_line_error(capsys)


def test_not_a_model_is_a_clear_error(capsys, tmp_path):
    bad = tmp_path / "bad.zip"
    bad.write_text("not a zip")
    assert main(["eval", "--agent", str(bad), "--suite", SUITE]) == 2
    assert "not a stable-baselines3 model" in _one_line_error(capsys)


def test_model_for_another_observation_space_is_a_clear_error(tiny_run, capsys, tmp_path):
    suite = tmp_path / "other_obs.yaml"
    suite.write_text(open(SUITE_V0).read() + "env_kwargs: {observation: {n_ahead: 3}}\n")
    assert main(["eval", "--agent", str(tiny_run / "model.zip"), "--suite", str(suite)]) == 2
    err = _one_line_error(capsys)
    assert "trained for observation space" in err and "config.yaml" in err


def test_bench_list(capsys):
    assert main(["bench", "--list"]) == 0
    assert "bench" in capsys.readouterr().out
    assert main(["bench", "no_such_benchmark"]) == 2
