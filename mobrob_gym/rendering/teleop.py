"""Drive the robot with the keyboard, for teaching: dead reckoning drifts, MCL recovers.

:class:`Teleop` runs a ``mobrob_gym`` env step by step under keyboard control (or a scripted
key sequence) and draws each step in a window (``mode="human"``) or off-screen
(``mode="rgb_array"``). Beside the env's own localiser it runs dead reckoning on the same
encoder increments and readings (:class:`WithDeadReckoning`) and draws it on the same frame:
the MCL particles and estimate, and the dead-reckoning pose as a hollow outline of the robot
with its 95 % ellipse and trail. Drive a few laps and the outline drifts off while the particles
stay on the robot; press K (kidnap: the robot is teleported along the path, no localiser is
told) and watch MCL's particles spread and gather again on the robot while dead reckoning
carries on from where it was. The keys: :mod:`mobrob_gym.rendering.teleop_keys`.

Why not ``gymnasium.utils.play.play``: its ``keys_to_action`` fits our continuous actions
(:func:`~mobrob_gym.rendering.teleop_keys.keys_to_action` gives it every combination of the
driving keys, and that works: ``play(env, keys_to_action=keys_to_action("differential"),
noop=np.zeros(2, np.float32))``), but every value of that mapping must be an action, so a key
cannot kidnap, reset or quit (only Esc and the window close end it; it resets only when an
episode ends); it scales the env's rgb frame by pixels, where zooming here redraws the world
at a larger scale; it draws only the env's frame (no dead reckoning beside it); its loop takes
keys only from pygame's event queue and runs until the window closes, so a headless test can
only time events from its callback; and importing it switches matplotlib to the TkAgg backend
(on a machine without Tk it then warns that matplotlib is not installed). Hence this loop:
one :meth:`Teleop.tick` per control step, keys from pygame's events or a
:class:`~mobrob_gym.rendering.teleop_keys.KeyScript`, through the same key-to-action path.

Headless: ``mode="rgb_array"`` with a script needs no display; ``mode="human"`` under
``SDL_VIDEODRIVER=dummy`` takes key events posted with ``pygame.event.post``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

import numpy as np

from mobrob_gym.localisation.base import Localiser
from mobrob_gym.rendering.config import RenderConfig
from mobrob_gym.rendering.palette import import_pygame
from mobrob_gym.rendering.renderer import Renderer
from mobrob_gym.rendering.teleop_keys import (
    DRIVE_CONTROLS,
    KEY_CONTROLS,
    KeyScript,
    action_for,
    key_constant,
)

__all__ = ["StepRecord", "Teleop", "TeleopResult", "WithDeadReckoning", "attach_dead_reckoning"]

TITLE = "mobrob play: arrows/WASD drive, K kidnap, R reset, N next episode, Q/Esc quit"


class WithDeadReckoning(Localiser):
    """The env's localiser (``primary``: what the env observes and returns) with dead
    reckoning (``ghost``) run beside it through its own ``step`` on the same increments and
    readings. The primary's results are those it gives alone (the ghost draws no random
    numbers and shares no state); its other attributes (``particles``, ``weights``) read
    through."""

    name = "with_dead_reckoning"

    def __init__(self, primary: Localiser, ghost: Localiser) -> None:
        self.primary = primary
        self.ghost = ghost
        self.use_gyro = primary.use_gyro

    def __getattr__(self, name: str) -> Any:
        if name in ("primary", "ghost"):  # not set yet (unpickling): no recursion
            raise AttributeError(name)
        return getattr(self.primary, name)

    def reset(self, pose=None, spread=None, mode: str = "tracking") -> None:
        self.primary.reset(pose, spread, mode)
        self.ghost.reset(pose, spread, mode)

    def predict(self, increments: np.ndarray, dtheta: float | None = None) -> None:
        self.primary.predict(increments, dtheta)
        self.ghost.predict(increments, dtheta)

    def update(self, readings: Any) -> None:
        self.primary.update(readings)
        self.ghost.update(readings)

    def step(self, increments: np.ndarray, readings: Any) -> Any:
        self.ghost.step(increments, readings)
        return self.primary.step(increments, readings)

    def estimate(self) -> Any:
        return self.primary.estimate()


def attach_dead_reckoning(env: Any) -> Localiser | None:
    """Run dead reckoning beside the env's localiser for the current episode (after
    ``reset``; the env builds a new localiser on each reset). It starts where the env's
    localiser is told the robot starts (the nominal start, ``start.spread``; in global mode
    too: dead reckoning cannot localise globally), with the env's localiser config (its
    motion noise, ``use_gyro``). Returns the dead-reckoning localiser; None (nothing attached)
    when the env's localiser is dead reckoning already."""
    from mobrob_gym.localisation import make_localiser

    u = env.unwrapped
    view = u.episode_view
    if view is None:
        raise RuntimeError("call env.reset() before attach_dead_reckoning()")
    if getattr(view.localiser, "name", "") == "odometry":
        return None
    cfg = u.config
    ghost = make_localiser("odometry", view.vehicle.odometry, view.localiser_map, None,
                           cfg.localiser)  # fmt: skip
    ghost.reset(np.asarray(view.nominal_start, dtype=float), np.asarray(cfg.start.spread))
    ghost.update(view.readings)
    u.use_localiser(WithDeadReckoning(view.localiser, ghost))
    return ghost


class StepRecord(NamedTuple):
    """One control step of a session (``Teleop(record=True)``)."""

    episode: int  # [-] episodes started before this step's, counting from 1
    t: float  # [s] simulated time since the episode's reset, after the step
    held: frozenset[str]  # the driving controls held
    action: np.ndarray  # (2,) the action sent
    true_pose: np.ndarray  # (3,) [m, m, rad] after the step
    estimate: np.ndarray  # (3,) the env's localiser's estimate
    ghost: np.ndarray | None  # (3,) dead reckoning's estimate (None without one)
    kidnapped: bool  # the kidnapping has happened in this episode


@dataclass
class TeleopResult:
    """How a session went: its steps, episodes, kidnaps, why it ended, its last frame."""

    steps: int = 0  # [-] control steps driven
    episodes: int = 0  # [-] episodes started (resets, automatic ones included)
    kidnaps: int = 0  # [-] kidnaps asked for
    ended_by: str = ""  # "quit" (key or window), "script" (it ran out) or "max_steps"
    frame: np.ndarray | None = None  # (H, W, 3) uint8, the last frame drawn
    history: list[StepRecord] = field(default_factory=list)  # with record=True


def _end_reason(info: dict[str, Any], truncated: bool) -> str:
    if info.get("is_success"):
        return "path completed"
    if info.get("collision"):
        return "collision"
    for key in ("off_track", "lost_belief", "stalled"):
        if info.get(key):
            return key.replace("_", " ")
    return "time limit" if truncated else "ended"


class Teleop:
    """A keyboard (or scripted) driving session of ``env`` (see the module docstring).

    Args:
        env: a ``mobrob_gym`` env made without ``render_mode="human"`` (the session draws
            its own frames: ``render_size`` pixels, the env's ``render`` view).
        seed: the first episode's reset seed; R restarts with the same seed, N with the next.
        mode: ``"human"`` (a window; key events from pygame) or ``"rgb_array"``
            (off-screen; keys from ``script`` only).
        script: scripted keys (:func:`~mobrob_gym.rendering.teleop_keys.parse_keys`); the
            session ends when it runs out. In human mode without one, the keyboard drives.
        speed, turn: fractions of the vehicle's speed and turn limits the keys command [-].
        fps: the window's step rate [1/s]; None: real time (``env.metadata["render_fps"]``).
        ghost: run dead reckoning beside the env's localiser and draw it.
        record: keep a :class:`StepRecord` per step in the result's ``history``.

    An episode that ends (collision, off track, time limit, ...) restarts with the same seed
    (the panel says why it ended). :meth:`run` loops :meth:`tick` until the end.
    """

    def __init__(
        self,
        env: Any,
        *,
        seed: int = 0,
        mode: str = "human",
        script: KeyScript | None = None,
        speed: float = 0.6,
        turn: float = 1.0,
        fps: float | None = None,
        ghost: bool = True,
        record: bool = False,
    ) -> None:
        if getattr(env, "render_mode", None) == "human":
            raise ValueError(
                "make the env without render_mode='human': the session draws its own window"
            )
        if mode not in ("human", "rgb_array"):
            raise ValueError(f"mode must be 'human' or 'rgb_array', got {mode!r}")
        if mode == "rgb_array" and script is None:
            raise ValueError("mode='rgb_array' reads no keyboard: give a script")
        for name, value in (("speed", speed), ("turn", turn)):
            if not (isinstance(value, int | float) and 0.0 < value <= 1.0):
                raise ValueError(f"{name} must be in (0, 1] [-], got {value!r}")
        self.env = env
        self.seed = int(seed)
        self.mode = mode
        self.script = script
        self.speed, self.turn = float(speed), float(turn)
        self.ghost_enabled = bool(ghost)
        self.record = bool(record)
        u = env.unwrapped
        self.kind = u.vehicle_spec.kind
        cfg = u.config
        rate = float(fps) if fps is not None else float(env.metadata.get("render_fps", 20))
        if not (math.isfinite(rate) and rate > 0):
            raise ValueError(f"fps must be > 0 [1/s], got {fps!r}")
        render = RenderConfig(cfg.render_size, cfg.render_size, rate, cfg.render)
        self.renderer = Renderer.from_config(render, None, mode, title=TITLE)
        self.result = TeleopResult()
        self._keys_down: set[str] = set()  # key names held (human mode)
        self._tick = 0  # ticks of the session (the script's clock)
        self._ghost: Localiser | None = None
        self._last_end = ""
        self._start(self.seed)

    # -- episodes ----------------------------------------------------------------------------

    def _start(self, seed: int) -> None:
        self.env.reset(seed=seed)
        self.result.episodes += 1
        self._ghost = attach_dead_reckoning(self.env) if self.ghost_enabled else None
        self._trails: tuple[list, list, list] = ([], [], [])  # true, estimate, ghost (x, y)
        self._was_kidnapped = False
        view = self.env.unwrapped.episode_view
        self.renderer.set_bounds(view.map.bounds)
        self._record_trails(view)
        self._draw()

    def _record_trails(self, view: Any) -> None:
        poses = [view.true_pose, view.estimate.pose]
        if self._ghost is not None:
            poses.append(self._ghost.estimate().pose)
        for trail, pose in zip(self._trails, poses, strict=False):
            trail.append((float(pose[0]), float(pose[1])))
            if len(trail) > 4000:
                del trail[0]

    # -- keys --------------------------------------------------------------------------------

    def _poll_events(self) -> frozenset[str]:
        """The taps since the last tick; the held keys updated (human mode)."""
        if self.mode != "human" or self.renderer.user_closed:
            return frozenset({"quit"}) if self.renderer.user_closed else frozenset()
        pg = import_pygame()
        names = {key_constant(pg, k): k for k in KEY_CONTROLS}
        taps = set()
        for event in pg.event.get():  # all of them: a full queue would drop key events
            if event.type == pg.QUIT:
                taps.add("quit")
                continue
            if event.type not in (pg.KEYDOWN, pg.KEYUP):
                continue
            key = names.get(event.key)
            if key is None:
                continue
            control = KEY_CONTROLS[key]
            if event.type == pg.KEYUP:
                self._keys_down.discard(key)
            elif control in DRIVE_CONTROLS:
                self._keys_down.add(key)
            else:
                taps.add(control)
        return frozenset(taps)

    def controls(self) -> tuple[frozenset[str], frozenset[str]]:
        """This tick's ``(held driving controls, taps)``: the script's (quit from the window
        as well) or the keyboard's."""
        taps = self._poll_events()
        if self.script is not None:
            held, script_taps = self.script.at(self._tick)
            return held, script_taps | (taps & {"quit"})
        return frozenset(KEY_CONTROLS[k] for k in self._keys_down), taps

    # -- the loop ----------------------------------------------------------------------------

    def tick(self) -> bool:
        """One control step: read the keys, act on the taps, step the env with the action of
        the held keys, draw. False when the session has ended (quit, or the script ran out)."""
        if self.result.ended_by:
            return False
        if self.script is not None and self._tick >= self.script.length:
            self.result.ended_by = "script"
            return False
        held, taps = self.controls()
        self._tick += 1
        if "quit" in taps:
            self.result.ended_by = "quit"
            return False
        if "next" in taps:
            self.seed += 1
        if taps & {"reset", "next"}:
            self._last_end = "reset" if "reset" in taps else f"next episode (seed {self.seed})"
            self._start(self.seed)
        if "kidnap" in taps:
            self.env.unwrapped.kidnap()
            self.result.kidnaps += 1
        action = action_for(held, self.kind, self.speed, self.turn)
        _, _, terminated, truncated, info = self.env.step(action)
        self.result.steps += 1
        view = self.env.unwrapped.episode_view
        if view.kidnapped and not self._was_kidnapped:
            self._trails[0].clear()  # the true trail starts again where the robot was put
        self._was_kidnapped = view.kidnapped
        self._record_trails(view)
        if self.record:
            ghost = None if self._ghost is None else self._ghost.estimate().pose.copy()
            self.result.history.append(StepRecord(
                self.result.episodes, view.t, held, action, view.true_pose,
                np.array(view.estimate.pose, dtype=float), ghost, view.kidnapped,
            ))  # fmt: skip
        self._draw()
        if terminated or truncated:
            self._last_end = f"{_end_reason(info, truncated)} at {view.t:.1f} s"
            self._start(self.seed)
        return True

    def run(self, max_steps: int | None = None) -> TeleopResult:
        """:meth:`tick` until the session ends or ``max_steps`` steps; returns the result
        (its ``frame``: the last one drawn). Closes the window."""
        try:
            while max_steps is None or self.result.steps < max_steps:
                if not self.tick():
                    break
            else:
                self.result.ended_by = "max_steps"
        finally:
            self.close()
        return self.result

    def close(self) -> None:
        """Keep the last frame in the result and close the window (safe twice)."""
        frame = self.renderer.frame()
        if frame is not None:
            self.result.frame = frame
        self.renderer.close()

    # -- drawing -----------------------------------------------------------------------------

    def scene(self) -> Any:
        """The frame's :class:`~mobrob_gym.rendering.scene.Scene`: the env's, with dead
        reckoning beside it, and the session's lines in the panel."""
        from mobrob_gym.envs.scene import make_scene

        view = self.env.unwrapped.episode_view
        true, est, ghost_trail = self._trails
        scene = make_scene(view, (true, est))
        text = dict(scene.text)
        extra: dict[str, Any] = {}
        if self._ghost is not None:
            g = self._ghost.estimate()
            err = math.hypot(float(g.pose[0] - view.true_pose[0]),
                             float(g.pose[1] - view.true_pose[1]))  # fmt: skip
            text["DR error"] = f"{err:.3f} m"
            extra = {"ghost_pose": g.pose, "ghost_cov": g.cov,
                     "ghost_trail": ghost_trail if len(ghost_trail) > 1 else None}  # fmt: skip
        if view.kidnapped:
            text["kidnapped"] = "yes"
        if self._last_end:
            text["last"] = self._last_end
        return replace(scene, text=text, **extra)

    def _draw(self) -> None:
        if self.renderer.user_closed:
            return
        self.renderer.draw(self.scene())
