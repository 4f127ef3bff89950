"""Shared fixtures: one tiny PPO run (a few thousand steps), trained once per session."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

REPO = Path(__file__).resolve().parents[2]
TINY_PPO = REPO / "configs" / "ppo" / "ppo_tiny.yaml"
TINY_SUITE = REPO / "configs" / "benchmark" / "tiny.yaml"


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished ppo_tiny run folder, trained through the CLI."""
    from agents.cli import main

    runs = tmp_path_factory.mktemp("runs")
    rc = main(
        [
            "train",
            "--config",
            str(TINY_PPO),
            "--runs-dir",
            str(runs),
            "--name",
            "tiny",
            "--no-progress-bar",
        ]
    )
    assert rc == 0
    return runs / "tiny"
