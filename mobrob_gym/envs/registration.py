"""The registered environment ids (registered on ``import mobrob_gym``)."""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

__all__ = ["ENV_IDS", "VEHICLE_ENV_IDS", "register_envs"]

ENTRY_POINT = "mobrob_gym.envs.path_follow:PathFollowEnv"
MAX_EPISODE_STEPS = 1000  # 50 s of simulated time at the default 20 Hz control rate

VEHICLE_ENV_IDS = {
    "differential": "mobrob_gym/PathFollow-v0",
    "tricycle_front": "mobrob_gym/PathFollowTricycleFront-v0",
    "tricycle_rear": "mobrob_gym/PathFollowTricycleRear-v0",
    "ackermann": "mobrob_gym/PathFollowAckermann-v0",
}
ENV_IDS = tuple(VEHICLE_ENV_IDS.values())


def register_envs() -> None:
    """Register every id once (idempotent: re-importing the package is harmless)."""
    for vehicle, env_id in VEHICLE_ENV_IDS.items():
        if env_id in registry:
            continue
        kwargs = {} if vehicle == "differential" else {"vehicle": vehicle}
        register(
            id=env_id, entry_point=ENTRY_POINT, max_episode_steps=MAX_EPISODE_STEPS, kwargs=kwargs
        )
