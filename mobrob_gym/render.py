"""Drawing the environment with pygame (imported lazily; ``import mobrob_gym`` never loads it).

The env fills a :class:`Scene` each frame (world units) and hands it to a :class:`Renderer`::

    renderer = Renderer(600, 600, bounds=map.bounds, mode="rgb_array", fps=20)
    frame = renderer.draw(Scene(walls=..., path_points=..., robot_pose=..., ...))  # (H, W, 3)
    renderer.close()

``mode="rgb_array"`` draws off-screen (no display needed); ``mode="human"`` opens a window
(headless: ``SDL_VIDEODRIVER=dummy``). ``follow=True`` centres the view on the robot, ``zoom``
magnifies (or ``view_size`` [m] sets the followed view's side); ``particle_size`` [px] and
``particle_alpha`` make a converged belief visible (:class:`ViewConfig`, the env's ``render``
section). The implementation lives in :mod:`mobrob_gym.rendering`.

Demo: ``python -m mobrob_gym.render [OUT.png]`` renders a square room with a path, a robot,
300 particles and 16 beams to ``OUT.png`` (default ``/tmp/mobrob_render_demo.png``) and prints
the draw time per frame.
"""

from __future__ import annotations

from mobrob_gym.rendering import (
    COLOURS,
    RENDER_MODES,
    RenderConfig,
    Renderer,
    Scene,
    ViewConfig,
    ViewTransform,
)

__all__ = [
    "COLOURS",
    "RENDER_MODES",
    "RenderConfig",
    "Renderer",
    "Scene",
    "ViewConfig",
    "ViewTransform",
]

if __name__ == "__main__":
    from mobrob_gym.rendering.demo import main

    raise SystemExit(main())
