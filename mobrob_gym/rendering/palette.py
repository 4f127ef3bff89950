"""Colours (RGB 0-255) and pixel sizes of every drawn part, and the lazy pygame import."""

from __future__ import annotations

import os
from types import ModuleType

__all__ = ["COLOURS", "import_pygame"]

COLOURS: dict[str, tuple[int, int, int]] = {
    "background": (250, 250, 248),
    "grid": (232, 232, 232),
    "wall": (35, 35, 40),
    "landmark": (0, 120, 120),
    "corridor": (205, 225, 250),
    "corridor_edge": (150, 185, 235),
    "path": (30, 80, 210),
    "vertex": (20, 50, 150),
    "robot_body": (120, 200, 120),
    "robot_outline": (0, 70, 0),
    "wheel": (20, 20, 20),
    "heading": (0, 60, 0),
    "true_trail": (40, 150, 40),
    "estimate": (225, 60, 20),
    "estimate_wedge": (200, 40, 40),
    "estimate_trail": (240, 130, 100),
    "particle": (130, 40, 170),
    "ghost": (150, 95, 0),
    "ghost_trail": (215, 170, 90),
    "beam_hit": (255, 165, 70),
    "beam_miss": (190, 190, 175),
    "beam_end": (230, 110, 20),
    "target": (210, 0, 180),
    "gps": (0, 150, 210),
    "map_wall": (30, 140, 255),
    "clutter": (235, 120, 0),
    "clutter_fill": (255, 228, 195),
    "patch": (60, 170, 200),
    "patch_edge": (40, 130, 160),
    "person": (225, 30, 135),
    "person_outline": (110, 0, 60),
    "beam_dropped": (175, 165, 215),
    "beam_dropped_end": (120, 100, 190),
    "text": (20, 20, 20),
    "panel": (255, 255, 255),
}

_PYGAME: ModuleType | None = None


def import_pygame() -> ModuleType:
    """pygame, imported on first use (so ``import mobrob_gym`` never loads it)."""
    global _PYGAME
    if _PYGAME is None:
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        try:
            import pygame
        except ImportError as exc:  # pragma: no cover - depends on the install
            raise ImportError(
                "rendering needs pygame; install it with: pip install 'mobrob-gym[render]'"
            ) from exc
        _PYGAME = pygame
    return _PYGAME
