"""agents/seed_pick.py: the better of two training seeds by the config's rule, shipped."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
import yaml

from agents.seed_pick import (
    SHIPPED_FILES,
    VEHICLES,
    main,
    pick,
    run_score,
    set_config_seed,
    ship,
)

ROOT = Path(__file__).resolve().parents[2]


def _run(folder: Path, select_by: str, success: float, xte: float, ret: float) -> Path:
    folder.mkdir(parents=True)
    best = {"timesteps": 25_000, "success_rate": success, "cross_track_rms": xte,
            "mean_return": ret, "select_by": select_by}  # fmt: skip
    (folder / "best.json").write_text(json.dumps(best))
    for name in SHIPPED_FILES:
        if name != "best.json":
            (folder / name).write_text(f"{folder.name}/{name}")
    return folder


def test_the_higher_score_by_the_runs_rule_wins_and_a_tie_keeps_the_lower_seed(tmp_path):
    a = run_score(_run(tmp_path / "a", "success_xte", 1.0, 0.030, 90.0), 0)
    b = run_score(_run(tmp_path / "b", "success_xte", 1.0, 0.026, 80.0), 1)
    assert pick([a, b]) is b  # the same success, the lower cross-track RMS
    c = run_score(_run(tmp_path / "c", "success_return", 0.95, 0.01, 200.0), 0)
    d = run_score(_run(tmp_path / "d", "success_return", 1.0, 0.05, 100.0), 1)
    assert pick([c, d]) is d  # success first
    e = run_score(_run(tmp_path / "e", "success_return", 1.0, 0.05, 100.0), 0)
    assert pick([d, e]) is e  # a tie: the lower seed
    with pytest.raises(ValueError, match="different rules"):
        pick([a, d])
    with pytest.raises(ValueError, match="no runs"):
        pick([])
    with pytest.raises(FileNotFoundError, match="no validated checkpoint"):
        run_score(tmp_path / "never", 0)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_the_seed_is_set_in_each_committed_config_and_nothing_else(tmp_path, vehicle):
    src = ROOT / "configs" / "ppo" / f"ppo_{vehicle}-v1.yaml"
    cfg = tmp_path / src.name
    shutil.copy(src, cfg)
    seed = yaml.safe_load(src.read_text())["mobrob"]["seed"]
    assert not set_config_seed(cfg, seed)  # already that seed: untouched
    assert set_config_seed(cfg, 7)
    before, after = yaml.safe_load(src.read_text()), yaml.safe_load(cfg.read_text())
    assert after["mobrob"]["seed"] == 7
    after["mobrob"]["seed"] = seed
    assert after == before
    assert len(cfg.read_text().splitlines()) == len(src.read_text().splitlines())  # comments kept
    (tmp_path / "bare.yaml").write_text("mobrob:\n  vec_env: dummy\n")
    with pytest.raises(ValueError, match="no 'seed:' line"):
        set_config_seed(tmp_path / "bare.yaml", 1)


def test_shipping_copies_the_run_and_sets_the_seed(tmp_path, capsys):
    runs = tmp_path / "runs"
    for seed, xte in ((0, 0.03), (1, 0.02)):
        _run(runs / f"ppo_differential-v1_s{seed}", "success_xte", 1.0, xte, 90.0)
    assert main(["--vehicle", "differential", "--runs-dir", str(runs)]) == 0
    out = capsys.readouterr().out
    assert "seed 1: success_xte [1.0, -0.02] at 25000 steps  <- ships" in out
    cfg = tmp_path / "ppo.yaml"
    shutil.copy(ROOT / "configs" / "ppo" / "ppo_differential-v1.yaml", cfg)
    best = pick([run_score(runs / f"ppo_differential-v1_s{s}", s) for s in (0, 1)])
    ship(best, tmp_path / "model", cfg)
    for name in SHIPPED_FILES:
        assert (tmp_path / "model" / name).read_bytes() == (best.run_dir / name).read_bytes()
    assert yaml.safe_load(cfg.read_text())["mobrob"]["seed"] == 1
    (best.run_dir / "model.zip").unlink()
    with pytest.raises(FileNotFoundError, match=r"model\.zip"):
        ship(best, tmp_path / "model2", cfg)
    with pytest.raises(SystemExit):  # a run that is missing: a usage error, no traceback
        main(["--vehicle", "ackermann", "--runs-dir", str(runs)])
    assert "no validated checkpoint" in capsys.readouterr().err
