"""How frames look: :class:`ViewConfig` (the env's ``render`` config section) and
:class:`RenderConfig` (a :class:`~mobrob_gym.rendering.renderer.Renderer`'s: canvas size, frame
rate and a view). Pure dataclasses; nothing here imports pygame.

The env's frame side is ``render_size`` and its frame rate the control rate, so the env's
section holds only the view::

    gym.make("mobrob_gym/PathFollow-v1", render_mode="rgb_array",
             render={"follow": True, "zoom": 3.0, "particle_size": 4})

Rendering options never change an episode: the renderer only reads the episode's view.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mobrob_gym.config import check_in_range, check_int, check_positive

__all__ = ["RenderConfig", "ViewConfig"]


def _check_bool(name: str, value: object) -> None:
    if not isinstance(value, bool):
        raise ValueError(f"{name} must be true or false, got {value!r}")


@dataclass(frozen=True)
class ViewConfig:
    """Where the frame looks and how its parts are drawn (the env's ``render`` section).

    ``follow=False`` fits the whole map (the env's map bounds) on the canvas; ``zoom`` then
    magnifies about the map's centre. ``follow=True`` centres every frame on the true robot,
    at ``zoom`` times the whole-map scale, or ``view_size`` metres across (give one of the two).
    Converged particles sit on a few pixels around the robot: ``particle_size`` and
    ``particle_alpha`` make them stand out (the heading tick grows with the dot).
    """

    follow: bool = False  # centre the view on the true robot each frame
    zoom: float = 1.0  # [-] magnification over the whole-map view (> 1: closer)
    view_size: float | None = None  # [m] side of the followed view; None: map side / zoom
    particle_size: int = 3  # [px] side of a particle's square dot
    particle_alpha: float = 0.6  # [-] opacity of the lightest particle (the heaviest: 1)
    margin: int = 20  # [px] free border around the fitted map
    legend: bool = True  # colour key of the drawn parts (bottom right; canvas >= 300 px)
    panel: bool = True  # the text panel (top left; canvas >= 200 px)

    def __post_init__(self) -> None:
        _check_bool("render.follow", self.follow)
        check_in_range("render.zoom", self.zoom, 0.05, 100.0, "-")
        if self.view_size is not None:
            check_positive("render.view_size", self.view_size, "m")
            if self.zoom != 1.0:
                raise ValueError(
                    f"render.view_size ({self.view_size} m) and render.zoom ({self.zoom}) both "
                    "set the followed view's scale; give one of them"
                )
            if not self.follow:
                raise ValueError(
                    f"render.view_size ({self.view_size} m) is the followed view's side; set "
                    "render.follow=True, or use render.zoom for the whole-map view"
                )
        check_int("render.particle_size", self.particle_size, 1, 15, unit="px")
        check_in_range("render.particle_alpha", self.particle_alpha, 0.05, 1.0, "-")
        check_int("render.margin", self.margin, 0, unit="px")
        _check_bool("render.legend", self.legend)
        _check_bool("render.panel", self.panel)

    def followed_side(self, fitted_side: float) -> float:
        """The side [m] of the followed view, given the whole-map view's side [m]."""
        if self.view_size is not None:
            return float(self.view_size)
        return fitted_side / self.zoom


@dataclass(frozen=True)
class RenderConfig:
    """A renderer's canvas and frame rate, and its :class:`ViewConfig`."""

    width: int = 600  # [px]
    height: int = 600  # [px]
    fps: float = 20.0  # [1/s] frame-rate cap of the human window
    view: ViewConfig = field(default_factory=ViewConfig)

    def __post_init__(self) -> None:
        check_int("render.width", self.width, 64, unit="px")
        check_int("render.height", self.height, 64, unit="px")
        check_positive("render.fps", self.fps, "1/s")
        if not isinstance(self.view, ViewConfig):
            raise ValueError(f"render.view must be a ViewConfig, got {type(self.view).__name__}")
        margin = self.view.margin
        if 2 * margin >= min(self.width, self.height):
            raise ValueError(
                f"render.margin must be < half the smaller side [px], got {margin} for "
                f"{self.width}x{self.height}; use a smaller margin"
            )
