"""The :class:`Renderer`: draws a :class:`Scene` to an RGB array or a window.

``rgb_array`` draws on an off-screen ``pygame.Surface`` (no display, no window, no
``SDL_VIDEODRIVER`` needed) and returns an (H, W, 3) uint8 frame. ``human`` opens a window
(headless CI: set ``SDL_VIDEODRIVER=dummy``), pumps its events and caps the rate at ``fps``.

The static map (grid, corridor, path, walls, landmarks, scale bar, legend) is drawn once into a
cached background and blitted each frame while the map and the view stay the same; with
``follow=True`` the view moves with the robot, so it is redrawn each frame (clipped to the view).
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from mobrob_gym.rendering import belief_layers, layers, world_layers
from mobrob_gym.rendering.config import RenderConfig, ViewConfig
from mobrob_gym.rendering.palette import COLOURS, import_pygame
from mobrob_gym.rendering.scene import Scene
from mobrob_gym.rendering.view import ViewTransform

__all__ = ["RENDER_MODES", "RenderConfig", "Renderer"]

RENDER_MODES = ("rgb_array", "human")
# [px] the smallest canvas side on which the colour key / the text panel is drawn: their
# text cannot shrink below a readable 11-12 px, so on smaller frames they would hide the map
MIN_SIDE = {"legend": 300, "panel": 200}


def _count(items: Any) -> int:
    """The number of rows of an optional scene array (0 for None)."""
    return 0 if items is None else len(items)


def _pad_bounds(extent: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """Bounds fitted to the scene: a little padding, and at least 1 m on each side."""
    xmin, ymin, xmax, ymax = extent
    cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)
    half_w = max(0.5 * (xmax - xmin) * 1.03, 0.5)
    half_h = max(0.5 * (ymax - ymin) * 1.03, 0.5)
    return (cx - half_w, cy - half_h, cx + half_w, cy + half_h)


class Renderer:
    """Draws :class:`Scene` frames with pygame (imported only when a renderer is built).

    Args:
        width, height: canvas size [px].
        bounds: world rectangle ``(xmin, ymin, xmax, ymax)`` [m] to fit on screen (aspect ratio
            kept, y up, ``margin`` [px] border); None fits the scene's static parts (walls,
            path, landmarks) and refits when they change.
        mode: ``"rgb_array"`` (``draw`` returns the frame) or ``"human"`` (a window).
        fps: frame-rate cap of the human window [1/s].
        margin, follow, view_size, zoom, particle_size, particle_alpha, legend, panel: the
            view, see :class:`~mobrob_gym.rendering.config.ViewConfig`.
        title: window caption (human mode).

    ``draw(scene)`` returns an (H, W, 3) uint8 array in ``rgb_array`` mode, None in ``human``
    mode. Closing the window sets ``user_closed``; later human draws then do nothing.
    A renderer pickles without its pygame state (rebuilt lazily on the next draw).
    """

    def __init__(
        self,
        width: int = 600,
        height: int = 600,
        bounds: tuple[float, float, float, float] | None = None,
        mode: str = "rgb_array",
        fps: float = 20.0,
        *,
        margin: int = 20,
        follow: bool = False,
        view_size: float | None = None,
        zoom: float = 1.0,
        particle_size: int = 3,
        particle_alpha: float = 0.6,
        legend: bool = True,
        panel: bool = True,
        title: str = "mobrob-gym",
    ) -> None:
        view = ViewConfig(
            follow=follow, zoom=zoom, view_size=view_size, particle_size=particle_size,
            particle_alpha=particle_alpha, margin=margin, legend=legend, panel=panel,
        )  # fmt: skip
        self._setup(RenderConfig(width, height, fps, view), bounds, mode, title)

    @classmethod
    def from_config(
        cls,
        config: RenderConfig,
        bounds: tuple[float, float, float, float] | None = None,
        mode: str = "rgb_array",
        title: str = "mobrob-gym",
    ) -> Renderer:
        """A renderer from a :class:`RenderConfig` (canvas, frame rate and view)."""
        self = cls.__new__(cls)
        self._setup(config, bounds, mode, title)
        return self

    def _setup(
        self,
        config: RenderConfig,
        bounds: tuple[float, float, float, float] | None,
        mode: str,
        title: str,
    ) -> None:
        if mode not in RENDER_MODES:
            raise ValueError(f"render mode must be one of {RENDER_MODES}, got {mode!r}")
        self.config = config
        self.mode = mode
        self.title = title
        self.bounds = None if bounds is None else self._checked_bounds(bounds)
        self.user_closed = False
        self._reset_pygame_state()

    def _reset_pygame_state(self) -> None:
        self._canvas: Any = None
        self._window: Any = None
        self._clock: Any = None
        self._fonts: tuple[Any, Any] | None = None
        self.fonts_available: bool | None = None  # None until the first draw
        self._bg: Any = None
        self._bg_key: Any = None
        self._fit_key: Any = None
        self._fit_bounds: tuple[float, float, float, float] | None = None
        self.view: ViewTransform | None = None  # the transform of the last frame

    @staticmethod
    def _checked_bounds(bounds: Any) -> tuple[float, float, float, float]:
        b = tuple(float(v) for v in bounds)
        if len(b) != 4:
            raise ValueError(f"bounds must be (xmin, ymin, xmax, ymax) [m], got {bounds!r}")
        ViewTransform(b, 100, 100, 0)  # validates finiteness and order
        return b  # type: ignore[return-value]

    def set_bounds(self, bounds: tuple[float, float, float, float] | None) -> None:
        """Change the fitted world rectangle [m] (None: fit the scene); e.g. on a new map."""
        self.bounds = None if bounds is None else self._checked_bounds(bounds)
        self._bg_key = None

    def __getstate__(self) -> dict[str, Any]:
        return {"config": self.config, "mode": self.mode, "title": self.title,
                "bounds": self.bounds}  # fmt: skip

    def __setstate__(self, state: dict[str, Any]) -> None:
        self._setup(state["config"], state["bounds"], state["mode"], state["title"])

    # -- pygame resources --------------------------------------------------------------------

    def _load_fonts(self) -> tuple[Any, Any] | None:
        if self.fonts_available is None:
            pg = import_pygame()
            try:
                pg.font.init()
                size = max(12, round(self.config.height / 33))
                self._fonts = (pg.font.Font(None, size), pg.font.Font(None, max(11, size - 3)))
                self.fonts_available = True
            except Exception as exc:  # no SDL_ttf, missing font file ...
                self._fonts = None
                self.fonts_available = False
                warnings.warn(
                    f"pygame fonts unavailable ({exc}); frames are drawn without text "
                    "(install pygame with font support to get the text panel)",
                    RuntimeWarning,
                    stacklevel=3,
                )
        return self._fonts

    def _ensure_canvas(self) -> Any:
        pg = import_pygame()
        if self._canvas is None:
            self._canvas = pg.Surface((self.config.width, self.config.height), 0, 32)
        if self.mode == "human" and self._window is None:
            try:
                pg.display.init()
                self._window = pg.display.set_mode((self.config.width, self.config.height))
            except pg.error as exc:
                raise RuntimeError(
                    f"cannot open a render window ({exc}); on a machine without a display use "
                    "render_mode='rgb_array', or set SDL_VIDEODRIVER=dummy"
                ) from exc
            pg.display.set_caption(self.title)
            self._clock = pg.time.Clock()
        return self._canvas

    def close(self) -> None:
        """Close the window (if any) and drop the pygame surfaces; safe to call twice."""
        if self._window is not None:
            pg = import_pygame()
            pg.display.quit()
        self._reset_pygame_state()

    # -- drawing -----------------------------------------------------------------------------

    def _fitted_bounds(self, scene: Scene) -> tuple[float, float, float, float]:
        """The whole-map rectangle [m]: ``bounds``, else fitted to the scene's static parts
        (refitted when they change), else 8 m around the robot."""
        if self.bounds is not None:
            return self.bounds
        key = scene.static_key()
        if key != self._fit_key:
            extent = scene.extent()
            if extent is None and scene.robot_pose is not None:
                x, y = float(scene.robot_pose[0]), float(scene.robot_pose[1])
                extent = (x - 4.0, y - 4.0, x + 4.0, y + 4.0)
            self._fit_bounds = _pad_bounds(extent) if extent is not None else (-1, -1, 1, 1)
            self._fit_key = key
        return self._fit_bounds  # type: ignore[return-value]

    def _view_for(self, scene: Scene) -> ViewTransform:
        cfg, view = self.config, self.config.view
        fitted = ViewTransform(self._fitted_bounds(scene), cfg.width, cfg.height, view.margin)
        if view.follow:
            centre = scene.robot_pose if scene.robot_pose is not None else scene.estimate_pose
            if centre is not None and np.isfinite(centre[:2]).all():
                usable = min(cfg.width, cfg.height) - 2 * view.margin  # [px]
                side = view.followed_side(usable / fitted.scale)
                return ViewTransform.centred(
                    (centre[0], centre[1]), side, cfg.width, cfg.height, view.margin
                )
        if view.zoom == 1.0:
            return fitted
        xmin, ymin, xmax, ymax = fitted.bounds
        cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)
        hw, hh = 0.5 * (xmax - xmin) / view.zoom, 0.5 * (ymax - ymin) / view.zoom
        return ViewTransform((cx - hw, cy - hh, cx + hw, cy + hh), cfg.width, cfg.height,
                             view.margin)  # fmt: skip

    def _shows(self, part: str) -> bool:
        """Whether the ``legend`` or the ``panel`` is drawn: asked for in the view, and the
        canvas big enough that it leaves the picture visible (see ``MIN_SIDE``)."""
        side = min(self.config.width, self.config.height)
        return bool(getattr(self.config.view, part)) and side >= MIN_SIDE[part]

    def _legend_items(self, scene: Scene) -> list[tuple[str, tuple[int, int, int], str]]:
        items = []
        if len(scene.walls):
            items.append(("walls", COLOURS["wall"], "line"))
        if scene.map_walls is not None:
            items.append(("localiser's map", COLOURS["map_wall"], "line"))
        if _count(scene.clutter_boxes) + _count(scene.clutter_circles):
            items.append(("unmapped clutter", COLOURS["clutter"], "box"))
        if _count(scene.patch_circles) + _count(scene.patch_rects):
            items.append(("low friction", COLOURS["patch"], "box"))
        if _count(scene.people):
            items.append(("people", COLOURS["person"], "dot"))
        if scene.path_points is not None:
            items.append(("path", COLOURS["path"], "line"))
            if scene.corridor > 0:
                items.append(("corridor", COLOURS["corridor"], "box"))
        if scene.robot_pose is not None:
            items.append(("true robot", COLOURS["robot_body"], "box"))
        if scene.estimate_pose is not None:
            label = "estimate, 95%" if scene.estimate_cov is not None else "estimate"
            items.append((label, COLOURS["estimate"], "line"))
        if scene.particles is not None:
            items.append(("particles", COLOURS["particle"], "dot"))
        if scene.ghost_pose is not None:
            items.append((scene.ghost_label, COLOURS["ghost"], "line"))
        if scene.scan_ranges is not None:
            items.append(("beam hit", COLOURS["beam_hit"], "line"))
            items.append(("beam miss", COLOURS["beam_miss"], "line"))
            if scene.scan_dropped is not None:
                items.append(("beam dropped", COLOURS["beam_dropped"], "line"))
        if scene.target is not None:
            items.append(("target", COLOURS["target"], "dot"))
        if scene.gps is not None:
            items.append(("GPS fix", COLOURS["gps"], "dot"))
        if len(scene.landmarks):
            items.append(("landmarks", COLOURS["landmark"], "dot"))
        return items

    def _draw_static(self, surface: Any, scene: Scene, view: ViewTransform, fonts: Any) -> None:
        surface.fill(COLOURS["background"])
        layers.draw_grid(surface, view)
        if scene.path_points is not None:
            layers.draw_corridor(
                surface, view, scene.path_points, scene.path_closed, scene.corridor,
                scene.path_vertices,
            )  # fmt: skip
        if _count(scene.patch_circles) + _count(scene.patch_rects):  # translucent, on the band
            world_layers.draw_patches(
                surface, view, scene.patch_circles, scene.patch_rects, scene.floor_mu
            )
        if scene.path_points is not None:
            layers.draw_path(surface, view, scene.path_points, scene.path_closed,
                             scene.path_vertices)  # fmt: skip
        if len(scene.walls):
            layers.draw_walls(surface, view, scene.walls)
        if _count(scene.clutter_boxes) + _count(scene.clutter_circles):
            world_layers.draw_clutter(surface, view, scene.clutter_boxes, scene.clutter_circles)
        if scene.map_walls is not None and len(scene.map_walls):
            world_layers.draw_map_walls(surface, view, scene.map_walls)
        if len(scene.landmarks):
            layers.draw_landmarks(surface, view, scene.landmarks)
        small = fonts[1] if fonts else None
        layers.draw_scale_bar(surface, view, small)
        if self._shows("legend") and small is not None:
            items = self._legend_items(scene)
            layers.draw_panel(
                surface, small, [(label, "") for label, _, _ in items], "bottom_right",
                swatches=[(colour, kind) for _, colour, kind in items], columns=2, opacity=190,
            )  # fmt: skip

    def _compose(self, scene: Scene) -> Any:
        # a diverged belief (inf / nan) is drawn as far as it goes, without numpy warnings
        with np.errstate(all="ignore"):
            return self._compose_layers(scene)

    def _compose_layers(self, scene: Scene) -> Any:
        canvas = self._ensure_canvas()
        fonts = self._load_fonts()
        view = self._view_for(scene)
        self.view = view
        if self.config.view.follow:
            self._draw_static(canvas, scene, view, fonts)
        else:
            shown = self._shows("legend")
            legend = tuple(i[0] for i in self._legend_items(scene)) if shown else ()
            key = (scene.static_key(), view.key(), legend)
            if key != self._bg_key:
                if self._bg is None:
                    self._bg = canvas.copy()
                self._draw_static(self._bg, scene, view, fonts)
                self._bg_key = key
            canvas.blit(self._bg, (0, 0))

        if scene.true_trail is not None:
            layers.draw_trail(canvas, view, scene.true_trail, COLOURS["true_trail"])
        if scene.estimate_trail is not None:
            layers.draw_trail(canvas, view, scene.estimate_trail, COLOURS["estimate_trail"])
        if scene.ghost_trail is not None:
            layers.draw_trail(canvas, view, scene.ghost_trail, COLOURS["ghost_trail"])
        if scene.scan_ranges is not None:
            kept = slice(None) if scene.scan_dropped is None else ~scene.scan_dropped
            layers.draw_beams(canvas, view, scene.scan_pose, scene.scan_ranges[kept],
                              scene.scan_angles[kept], scene.scan_max_range)  # fmt: skip
            if scene.scan_dropped is not None and scene.scan_dropped.any():
                world_layers.draw_dropped_beams(canvas, view, scene.scan_pose,
                                                scene.scan_angles[scene.scan_dropped],
                                                scene.scan_max_range)  # fmt: skip
        if _count(scene.people):
            world_layers.draw_people(canvas, view, scene.people, scene.people_velocities)
        if scene.robot_pose is not None:
            layers.draw_robot(canvas, view, scene.robot_pose, scene.robot_length,
                              scene.robot_width, scene.robot_body_offset, scene.wheels)  # fmt: skip
        if scene.ghost_pose is not None:
            belief_layers.draw_ghost(
                canvas, view, scene.ghost_pose, scene.ghost_cov, scene.robot_length,
                scene.robot_width, scene.robot_body_offset,
            )  # fmt: skip
        if scene.estimate_pose is not None:
            length = 0.6 * scene.robot_length
            layers.draw_estimate(canvas, view, scene.estimate_pose, scene.estimate_cov, length)
        if scene.particles is not None:  # translucent, on top: a converged cloud sits on the robot
            style = self.config.view
            belief_layers.draw_particles(canvas, view, scene.particles, scene.particle_weights,
                                  style.particle_size, style.particle_alpha)  # fmt: skip
        if scene.target is not None:
            layers.draw_marker(canvas, view, scene.target, "target")
        if scene.gps is not None:
            layers.draw_marker(canvas, view, scene.gps, "gps")
        if self._shows("panel") and fonts is not None and scene.text:
            layers.draw_panel(canvas, fonts[0], scene.text, "top_left")
        return canvas

    def draw(self, scene: Scene) -> np.ndarray | None:
        """Draw ``scene``; the (H, W, 3) uint8 frame in rgb_array mode, None in human mode."""
        if not isinstance(scene, Scene):
            raise TypeError(f"draw() takes a Scene, got {type(scene).__name__}")
        if self.mode == "human" and self.user_closed:
            return None
        canvas = self._compose(scene)
        pg = import_pygame()
        if self.mode == "rgb_array":
            return self.frame()
        self._window.blit(canvas, (0, 0))
        if pg.event.get(pg.QUIT):
            self.close()
            self.user_closed = True
            return None
        pg.event.pump()
        pg.display.flip()
        self._clock.tick(self.config.fps)
        return None

    def frame(self) -> np.ndarray | None:
        """The last drawn frame as a new (H, W, 3) uint8 array, in either mode (human: what
        the window shows); None before the first draw."""
        if self._canvas is None:
            return None
        raw = bytearray(import_pygame().image.tobytes(self._canvas, "RGB"))
        return np.frombuffer(raw, dtype=np.uint8).reshape(self.config.height, self.config.width, 3)

    @property
    def pixels_per_metre(self) -> float:
        """Scale of the last frame [px/m] (nan before the first draw)."""
        return self.view.scale if self.view is not None else math.nan
