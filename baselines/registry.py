"""``make_controller``: a classical path follower for an env, with per-vehicle tuned defaults.

The defaults of each controller's parameters (its ``Params`` dataclass) are overridden by
``configs/baselines/<vehicle kind>.yaml`` (one mapping per controller name), then by the
keyword arguments given to :func:`make_controller`. An unknown controller name or parameter
raises ``ValueError`` naming the closest valid one.

Those files hold the parameters tuned per vehicle on the v1 world's validation tracks
(``configs/sweep/baselines_v1_*.yaml``, docs/baselines_results.md). The hand-set parameters
they replaced stay reachable by name: ``"pid:untuned"`` is the ``pid`` controller with
``configs/baselines/untuned/<vehicle kind>.yaml`` (a variant, :data:`VARIANTS`), so tuned and
untuned followers can be compared side by side. :data:`BASELINE_NAMES` lists every name.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from baselines.base import Controller
from baselines.pid_follower import PIDFollower
from baselines.pure_pursuit import PurePursuit
from baselines.stanley import Stanley
from baselines.steering import SteeringBehaviour
from baselines.stop_turn_go import StopTurnGo
from mobrob_gym.config import closest_key_hint, load_yaml, replace_nested

if TYPE_CHECKING:
    from mobrob_gym.world.vehicle_base import VehicleSpec

__all__ = [
    "BASELINE_NAMES",
    "CONFIG_DIR",
    "CONTROLLERS",
    "CONTROLLER_NAMES",
    "VARIANTS",
    "applies_to",
    "default_params",
    "describe_env",
    "make_controller",
]

CONTROLLERS: dict[str, type[Controller]] = {
    cls.name: cls for cls in (StopTurnGo, PIDFollower, SteeringBehaviour, PurePursuit, Stanley)
}
CONTROLLER_NAMES: tuple[str, ...] = tuple(CONTROLLERS)

#: where the per-vehicle defaults live (the repository's configs/baselines/)
CONFIG_DIR = Path(__file__).resolve().parent.parent / "configs" / "baselines"
#: named parameter sets besides the tuned defaults: ``"<controller>:<variant>"`` reads
#: ``CONFIG_DIR / <variant> / <vehicle kind>.yaml``
VARIANTS: tuple[str, ...] = ("untuned",)
#: every baseline name: the controllers (tuned defaults) and their variants
BASELINE_NAMES: tuple[str, ...] = CONTROLLER_NAMES + tuple(
    f"{name}:{variant}" for variant in VARIANTS for name in CONTROLLER_NAMES
)


def describe_env(env: Any) -> Any:
    """The ``EnvDescription`` (``vehicle``, ``layout``, ``control_dt``) of ``env``.

    ``env`` is a Gymnasium env (wrapped or not) or a stable-baselines3 VecEnv, described by
    ``mobrob_gym.describe``; an object that already has the three attributes is returned as is.
    """
    if all(hasattr(env, a) for a in ("vehicle", "layout", "control_dt")):
        return env
    import mobrob_gym

    describe = getattr(mobrob_gym, "describe", None)
    if describe is None:
        raise RuntimeError(
            "mobrob_gym.describe is missing: this mobrob_gym cannot describe an env; pass an "
            "EnvDescription(vehicle, layout, control_dt) instead"
        )
    return describe(env)


def applies_to(name: str, vehicle: VehicleSpec) -> bool:
    """Whether controller ``name`` (or a variant of it) can drive ``vehicle``."""
    base, _ = _check_name(name)
    return base != "stop_turn_go" or bool(vehicle.can_turn_in_place)


def _check_name(name: str) -> tuple[str, str | None]:
    """``(controller, variant or None)`` of a baseline name, else ``ValueError``."""
    base, _, variant = str(name).partition(":")
    if base not in CONTROLLERS or (variant and variant not in VARIANTS) or name == f"{base}:":
        raise ValueError(
            f"unknown controller {name!r}" + closest_key_hint(str(name), BASELINE_NAMES)
        )
    return base, variant or None


def default_params(name: str, kind: str, config: str | Path | Mapping | None = None) -> Any:
    """Controller ``name``'s parameters for vehicle ``kind``: dataclass defaults overridden by
    the vehicle's YAML (``config``: another YAML file, or a mapping of controller names to
    parameter mappings, replaces ``configs/baselines/<kind>.yaml``; a variant name
    ``"pid:untuned"`` reads ``configs/baselines/untuned/<kind>.yaml``)."""
    name, variant = _check_name(name)
    cls = CONTROLLERS[name]
    if config is None:
        path = (CONFIG_DIR / variant if variant else CONFIG_DIR) / f"{kind}.yaml"
        data: Mapping = load_yaml(path) if path.is_file() else {}
        where = str(path)
    elif isinstance(config, Mapping):
        data, where = config, "config"
    else:
        data, where = load_yaml(config), str(config)
    for key in data:
        if key not in CONTROLLERS:
            raise ValueError(
                f"{where}: unknown controller section {key!r}" + closest_key_hint(key, CONTROLLERS)
            )
    section = data.get(name) or {}
    return replace_nested(cls.Params(), section, where=f"{where}:{name}")


def make_controller(
    name: str, env: Any, config: str | Path | Mapping | None = None, **params: Any
) -> Controller:
    """Build controller ``name`` for ``env``.

    Args:
        name: one of :data:`BASELINE_NAMES`: a controller (``stop_turn_go``, ``pid``,
            ``steering``, ``pure_pursuit``, ``stanley``) with its tuned defaults, or a variant
            such as ``pid:untuned`` (the hand-set parameters).
        env: a Gymnasium env (wrapped or not), an SB3 VecEnv, or an ``EnvDescription``; its
            vehicle geometry and limits and its observation layout are read through
            ``mobrob_gym.describe``.
        config: a YAML file (or mapping) of per-controller defaults replacing
            ``configs/baselines/<vehicle kind>.yaml``.
        **params: overrides of the controller's parameters (see its ``Params`` dataclass).

    Raises:
        ValueError: unknown name or parameter (the message names the closest valid one), a bad
            parameter value, or a controller that does not apply to the vehicle
            (``stop_turn_go`` needs a vehicle that turns on the spot).
    """
    base, _ = _check_name(name)
    description = describe_env(env)
    p = default_params(name, str(description.vehicle.kind), config)
    if params:
        p = replace_nested(p, params, where=name)
    return CONTROLLERS[base](description, p)
