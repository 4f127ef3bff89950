"""Drawing the environment: a :class:`Scene` (what to draw, world units) and a
:class:`Renderer` (pygame, imported lazily: importing this package does not import pygame).

Modules: ``scene`` (the data), ``config`` (``ViewConfig``: the env's ``render`` section, and
``RenderConfig``), ``view`` (world-to-screen), ``palette`` (colours, lazy import), ``layers``
(one drawing function per part; ``belief_layers``: the particles and dead reckoning beside;
``world_layers``: the v1 world's parts), ``renderer`` (composition, caching, rgb_array /
human), ``demo`` (``python -m mobrob_gym.render``), ``teleop`` and ``teleop_keys`` (driving
with the keyboard: ``mobrob play``).
"""

from __future__ import annotations

from mobrob_gym.rendering.config import RenderConfig, ViewConfig
from mobrob_gym.rendering.palette import COLOURS
from mobrob_gym.rendering.renderer import RENDER_MODES, Renderer
from mobrob_gym.rendering.scene import Scene
from mobrob_gym.rendering.view import ViewTransform

__all__ = [
    "COLOURS",
    "RENDER_MODES",
    "RenderConfig",
    "Renderer",
    "Scene",
    "ViewConfig",
    "ViewTransform",
]
