"""Keys to actions for teleoperation: which key does what, the action of the keys held, and
scripted key sequences. Pure Python and numpy; pygame is imported only for its key codes.

Controls (a key's *name* is pygame's, ``pygame.key.name``):

====================  ==========  ==============================================================
keys                  control     effect
====================  ==========  ==============================================================
up, w                 forward     speed ``+speed`` (a fraction of the vehicle's ``max_speed``)
down, s               back        speed ``-speed``
left, a               left        differential: yaw rate ``+turn * max_turn`` (counter-clockwise);
                                  steered: the steering wheel turned left (``-`` for the
                                  rear-steered tricycle, whose action sign turns it right)
right, d              right       the other way
k                     kidnap      teleport the robot along the path (the localiser is not told)
r                     reset       restart the episode (the same seed)
n                     next        a new episode (the next seed)
q, escape             quit        end the session
====================  ==========  ==============================================================

forward and back together cancel, as do left and right. The four driving controls are *held*
(they act while the key is down); kidnap, reset, next and quit are *taps* (once per press).

A script is a list of ``(step, keys)`` pairs: from control step ``step`` on, the keys
``keys`` are held (until the next pair); a tap in ``keys`` fires once, at that step. In a file,
one pair per line, ``STEP KEYS`` with keys joined by ``+`` (``-`` for none; ``#`` starts a
comment)::

    0   up          # drive forward
    40  up+left     # and turn left
    60  k           # kidnap (and stop: no driving key)
    61  up
    150 q

The compact form ``--keys "up*40 up+left*20 k up*90 q"`` holds each combination for ``*N``
steps (1 without it); both forms give the same list (:func:`parse_keys`, :func:`parse_script`).
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "CONTROLS",
    "DRIVE_CONTROLS",
    "KEY_CONTROLS",
    "TAP_CONTROLS",
    "KeyScript",
    "action_for",
    "control_of",
    "key_constant",
    "keys_to_action",
    "parse_keys",
    "parse_script",
]

DRIVE_CONTROLS = ("forward", "back", "left", "right")
TAP_CONTROLS = ("kidnap", "reset", "next", "quit")
CONTROLS = DRIVE_CONTROLS + TAP_CONTROLS

KEY_CONTROLS: dict[str, str] = {
    "up": "forward",
    "w": "forward",
    "down": "back",
    "s": "back",
    "left": "left",
    "a": "left",
    "right": "right",
    "d": "right",
    "k": "kidnap",
    "r": "reset",
    "n": "next",
    "q": "quit",
    "escape": "quit",
}
_ALIASES = {"esc": "escape", **{c: c for c in CONTROLS}}


def control_of(name: str) -> str:
    """The control of a key name (``"up"``, ``"w"``, ``"escape"``) or of a control's own name
    (``"forward"``); ``ValueError`` naming the valid keys otherwise."""
    key = name.strip().lower()
    key = _ALIASES.get(key, key)
    if key in CONTROLS:
        return key
    if key not in KEY_CONTROLS:
        import difflib

        valid = sorted({*KEY_CONTROLS, *CONTROLS})
        close = difflib.get_close_matches(key, valid, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"unknown key {name!r}{hint} (keys: {', '.join(valid)})")
    return KEY_CONTROLS[key]


def _turn_sign(kind: str) -> float:
    """+1 where a positive turn action turns the robot left, -1 where it turns it right."""
    return -1.0 if kind == "tricycle_rear" else 1.0


def action_for(held: Iterable[str], kind: str, speed: float = 0.6, turn: float = 1.0) -> np.ndarray:
    """The action ``[speed, turn]`` (float32, in [-1, 1]) of the driving controls ``held``
    for a vehicle of ``kind`` (see the module docstring); ``speed`` and ``turn`` [-] are the
    fractions of the vehicle's limits the keys command."""
    held = set(held)
    a0 = speed * (("forward" in held) - ("back" in held))
    a1 = turn * _turn_sign(kind) * (("left" in held) - ("right" in held))
    return np.array([a0, a1], dtype=np.float32)


def keys_to_action(
    kind: str, speed: float = 0.6, turn: float = 1.0
) -> dict[tuple[int, ...], np.ndarray]:
    """The driving keys as ``gymnasium.utils.play``'s ``keys_to_action``: every combination
    of held driving keys (pygame key codes, sorted) to its action (:func:`action_for`); the
    ``noop`` is ``action_for((), kind)``, zeros."""
    from mobrob_gym.rendering.palette import import_pygame

    pg = import_pygame()
    drive = [k for k, c in KEY_CONTROLS.items() if c in DRIVE_CONTROLS]
    codes = {k: key_constant(pg, k) for k in drive}
    out: dict[tuple[int, ...], np.ndarray] = {}
    for mask in range(1, 2 ** len(drive)):
        keys = [k for i, k in enumerate(drive) if mask >> i & 1]
        combo = tuple(sorted(codes[k] for k in keys))
        out[combo] = action_for((KEY_CONTROLS[k] for k in keys), kind, speed, turn)
    return out


def key_constant(pg: Any, name: str) -> int:
    """pygame's key code of the key ``name`` of :data:`KEY_CONTROLS` (``K_UP``, ``K_w``)."""
    return int(getattr(pg, f"K_{name}" if len(name) == 1 else f"K_{name.upper()}"))


def _combo(text: str, where: str) -> frozenset[str]:
    if text.strip() in ("-", "none", ""):
        return frozenset()
    try:
        return frozenset(control_of(part) for part in text.split("+"))
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


@dataclass(frozen=True)
class KeyScript:
    """Scripted keys: ``pairs`` of ``(step, controls)``, steps strictly increasing from 0
    (see the module docstring). ``length``: the steps the script lasts (the last pair's
    step + its hold)."""

    pairs: tuple[tuple[int, frozenset[str]], ...]
    length: int

    def __post_init__(self) -> None:
        last = -1
        for step, controls in self.pairs:
            if not isinstance(step, int) or step <= last:
                raise ValueError(
                    f"script steps must be integers increasing from 0 [steps], got {step!r} "
                    f"after {last}"
                )
            unknown = set(controls) - set(CONTROLS)
            if unknown:
                raise ValueError(f"script step {step}: unknown controls {sorted(unknown)}")
            last = step
        if self.length <= last:
            raise ValueError(f"script length {self.length} must be > its last step {last}")

    def at(self, step: int) -> tuple[frozenset[str], frozenset[str]]:
        """``(held driving controls, taps)`` at control step ``step``: the driving controls
        of the last pair at or before ``step``, and the taps of a pair exactly at ``step``."""
        i = bisect.bisect_right([s for s, _ in self.pairs], step) - 1
        if i < 0:
            return frozenset(), frozenset()
        s, controls = self.pairs[i]
        held = frozenset(c for c in controls if c in DRIVE_CONTROLS)
        taps = frozenset(c for c in controls if c in TAP_CONTROLS) if s == step else frozenset()
        return held, taps

    @classmethod
    def of(cls, pairs: Sequence[tuple[int, Any]] | Mapping[int, Any]) -> KeyScript:
        """From ``(step, keys)`` pairs (or a mapping step -> keys), keys a ``+``-joined string
        or a sequence of key names."""
        items = sorted(pairs.items()) if isinstance(pairs, Mapping) else list(pairs)
        out = []
        for step, keys in items:
            where = f"script step {step}"
            if isinstance(keys, str):
                out.append((int(step), _combo(keys, where)))
            else:
                out.append((int(step), _combo("+".join(keys) if keys else "-", where)))
        last = out[-1][0] if out else -1
        return cls(tuple(out), last + 1)


def parse_script(text: str) -> KeyScript:
    """A script file's text (``STEP KEYS`` lines, see the module docstring)."""
    pairs = []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) != 2 or not parts[0].lstrip("-").isdigit():
            raise ValueError(
                f"script line {n}: expected 'STEP KEYS' (e.g. '40 up+left'), got {raw.strip()!r}"
            )
        pairs.append((int(parts[0]), _combo(parts[1], f"script line {n}")))
    if not pairs:
        raise ValueError("the script has no 'STEP KEYS' line")
    return KeyScript(tuple(pairs), pairs[-1][0] + 1)


def parse_keys(text: str) -> KeyScript:
    """The compact form ``"up*40 up+left*20 k q"``: each combination held for ``*N`` steps."""
    pairs = []
    step = 0
    for token in text.split():
        combo, _, count = token.partition("*")
        n = 1
        if count:
            if not count.isdigit() or int(count) < 1:
                raise ValueError(f"--keys {token!r}: the repeat after '*' must be an integer >= 1")
            n = int(count)
        pairs.append((step, _combo(combo, f"--keys {token!r}")))
        step += n
    if not pairs:
        raise ValueError("--keys is empty; give key combinations such as 'up*40 up+left*20'")
    return KeyScript(tuple(pairs), step)
