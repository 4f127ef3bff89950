"""ShardedVecEnv: ``n_envs`` envs in ``n_workers`` processes, each running a DummyVecEnv.

Stable-baselines3's :class:`~stable_baselines3.common.vec_env.SubprocVecEnv` starts one process
per env; with 8 envs on a 2-core machine, 8 processes contend for 2 cores and every env step
pays a pipe round trip. Here the envs are split into ``n_workers`` contiguous shards (envs
``0..k-1`` in worker 0, and so on); each worker holds its shard in an SB3
:class:`~stable_baselines3.common.vec_env.DummyVecEnv` and one ``step`` is one message per
worker. The workers step in parallel while the main process waits, so with ``n_workers`` =
cores the envs use every core and the policy runs in between.

Semantics are DummyVecEnv's but for the infos, which are not deep-copied (see
:class:`_ShardVecEnv`), (auto-reset, ``terminal_observation`` and ``TimeLimit.truncated``
in ``infos``, ``reset_infos``, seeds and options used once at the next :meth:`reset`), and
the results are the same arrays in the same order: a run with ShardedVecEnv is bit-identical
to one with DummyVecEnv of the same env factories (tested). Workers start with
``start_method`` (``forkserver`` by default, thread-safe next to torch; the factories must be
picklable, as :func:`agents.vec.make_env` partials are).
"""

from __future__ import annotations

import collections
import itertools
import multiprocessing as mp
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv
from stable_baselines3.common.vec_env.base_vec_env import (
    CloudpickleWrapper,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

__all__ = ["ShardedVecEnv", "shard_bounds"]


def shard_bounds(n_envs: int, n_workers: int) -> list[tuple[int, int]]:
    """Contiguous ``[lo, hi)`` env ranges of ``n_workers`` shards. The last is the main
    process's, which also runs the policy (in PPO's rollouts about as long as 1.5-2 env steps
    per vec step here): it gets one env fewer than an even share (at least one); the
    others share the rest evenly (sizes differing by at most 1)."""
    if n_workers < 1 or n_workers > n_envs:
        raise ValueError(f"n_workers must be in 1..n_envs ({n_envs}), got {n_workers}")
    if n_workers == 1:
        return [(0, n_envs)]
    last = max(1, round(n_envs / n_workers) - 1)
    rest, k = n_envs - last, n_workers - 1
    cuts = [round(i * rest / k) for i in range(k + 1)]
    return [*itertools.pairwise(cuts), (rest, n_envs)]


class _ShardVecEnv(DummyVecEnv):
    """SB3's DummyVecEnv, whose ``step_wait`` deep-copies every info dict at every step (a
    fifth of the time of a fast env's step); here ``copy_infos`` says what to do instead.
    A worker passes ``False``: the pipe pickles the infos, which copies them. The main shard
    passes ``True``: shallow copies of the dicts, and the terminal observation copied, so an
    env that refills one observation buffer cannot change it. (An env must not mutate an info
    it has returned; :class:`mobrob_gym.envs.PathFollowEnv` builds every one afresh.)"""

    def __init__(self, fns: Sequence[Callable[[], gym.Env]], copy_infos: bool) -> None:
        super().__init__(list(fns))
        self._copy_infos = copy_infos

    def step_wait(self) -> VecEnvStepReturn:
        # DummyVecEnv.step_wait of stable-baselines3 2.x but for the copy of the infos
        for i in range(self.num_envs):
            obs, self.buf_rews[i], terminated, truncated, info = self.envs[i].step(self.actions[i])
            self.buf_dones[i] = terminated or truncated
            info["TimeLimit.truncated"] = truncated and not terminated
            if self.buf_dones[i]:
                info["terminal_observation"] = _copy_obs(obs) if self._copy_infos else obs
                obs, self.reset_infos[i] = self.envs[i].reset()
            self.buf_infos[i] = info
            self._save_obs(i, obs)
        infos = [dict(i) for i in self.buf_infos] if self._copy_infos else list(self.buf_infos)
        return self._obs_from_buf(), np.copy(self.buf_rews), np.copy(self.buf_dones), infos


def _copy_obs(obs: Any) -> Any:
    if isinstance(obs, dict):
        return {k: np.array(v) for k, v in obs.items()}
    if isinstance(obs, tuple):
        return tuple(np.array(v) for v in obs)
    return np.array(obs)


def _worker(remote: Any, parent_remote: Any, fns: CloudpickleWrapper) -> None:
    """Serve one shard: a DummyVecEnv of ``fns.var`` answering the main process's commands."""
    parent_remote.close()
    try:
        venv = _ShardVecEnv(fns.var, copy_infos=False)
    except Exception as err:  # (a bad env config: say why in the main process)
        remote.send(err)
        remote.close()
        return
    try:
        while True:
            try:
                cmd, data = remote.recv()
            except EOFError:
                break
            if cmd == "close":
                break
            try:
                remote.send(_serve(venv, cmd, data))
            except Exception as err:  # (raised again in the main process)
                remote.send(err)
    except KeyboardInterrupt:
        pass
    finally:
        venv.close()
        remote.close()


def _serve(venv: _ShardVecEnv, cmd: str, data: Any) -> Any:
    """The answer to one command of the main process."""
    if cmd == "step":
        venv.step_async(data)
        obs, rews, dones, infos = venv.step_wait()
        return obs, rews, dones, infos, venv.reset_infos
    if cmd == "reset":
        venv._seeds, venv._options = list(data[0]), list(data[1])
        obs = venv.reset()
        return obs, venv.reset_infos
    if cmd == "get_attr":
        return venv.get_attr(data[0], data[1])
    if cmd == "has_attr":
        return venv.has_attr(data)
    if cmd == "set_attr":
        return venv.set_attr(data[0], data[1], data[2])
    if cmd == "env_method":
        name, args, kwargs, idx = data
        return venv.env_method(name, *args, indices=idx, **kwargs)
    if cmd == "is_wrapped":
        return venv.env_is_wrapped(data[0], data[1])
    if cmd == "get_images":
        return venv.get_images()
    if cmd == "spaces":
        return venv.observation_space, venv.action_space
    raise NotImplementedError(f"ShardedVecEnv worker: unknown command {cmd!r}")


class _MainShard:
    """A shard in the main process, behind the same ``send``/``recv`` as a worker's pipe: a
    command runs when sent (the main process sends to it last, after the workers); replies
    queue up in order, as on a pipe."""

    def __init__(self, fns: Sequence[Callable[[], gym.Env]]) -> None:
        self.venv = _ShardVecEnv(fns, copy_infos=True)
        self._out: collections.deque[Any] = collections.deque()

    def send(self, msg: tuple[str, Any]) -> None:
        cmd, data = msg
        if cmd == "close":
            self.venv.close()
            return
        try:
            self._out.append(_serve(self.venv, cmd, data))
        except Exception as err:  # (raised by recv, as a worker's would be)
            self._out.append(err)

    def recv(self) -> Any:
        return self._out.popleft()

    def close(self) -> None:
        pass


def _concat(parts: Sequence[VecEnvObs], space: spaces.Space) -> VecEnvObs:
    if isinstance(space, spaces.Dict):
        return {k: np.concatenate([p[k] for p in parts]) for k in space.spaces}  # type: ignore[index]
    if isinstance(space, spaces.Tuple):
        return tuple(np.concatenate([p[i] for p in parts]) for i in range(len(space.spaces)))  # type: ignore[index]
    return np.concatenate(parts)  # type: ignore[arg-type]


class ShardedVecEnv(VecEnv):
    """``len(env_fns)`` envs in ``n_workers`` processes (see the module docstring)."""

    def __init__(
        self,
        env_fns: Sequence[Callable[[], gym.Env]],
        n_workers: int,
        start_method: str = "forkserver",
        main_shard: bool = True,
    ) -> None:
        n_envs = len(env_fns)
        if n_envs == 0:
            raise ValueError("ShardedVecEnv needs at least one env factory")
        self.bounds = shard_bounds(n_envs, int(n_workers))
        self.waiting = False
        self.closed = False
        ctx = mp.get_context(start_method)
        self.remotes: list[Any] = []
        self.processes: list[Any] = []
        for k, (lo, hi) in enumerate(self.bounds):
            if main_shard and k == len(self.bounds) - 1:
                self.remotes.append(_MainShard(env_fns[lo:hi]))
                break
            remote, work_remote = ctx.Pipe()
            args = (work_remote, remote, CloudpickleWrapper(list(env_fns[lo:hi])))
            proc = ctx.Process(target=_worker, args=args, daemon=True)  # type: ignore[attr-defined]
            proc.start()
            work_remote.close()
            self.remotes.append(remote)
            self.processes.append(proc)
        self.remotes[0].send(("spaces", None))
        observation_space, action_space = self._gather(self.remotes[:1])[0]
        super().__init__(n_envs, observation_space, action_space)

    @property
    def n_workers(self) -> int:
        return len(self.bounds)

    @staticmethod
    def _post(remote: Any, msg: tuple[str, Any]) -> None:
        try:
            remote.send(msg)
        except (BrokenPipeError, OSError) as err:
            raise RuntimeError(f"a ShardedVecEnv worker died ({err!r})") from err

    @staticmethod
    def _gather(remotes: Sequence[Any]) -> list[Any]:
        """One reply from each of ``remotes``, all read before the first error (a shard's
        exception, or a dead worker's EOFError) is raised, so no reply is left behind."""
        out: list[Any] = []
        first: BaseException | None = None
        for remote in remotes:
            try:
                reply = remote.recv()
            except (EOFError, OSError) as err:
                reply = RuntimeError(f"a ShardedVecEnv worker died ({err!r})")
            if isinstance(reply, BaseException) and first is None:
                first = reply
            out.append(reply)
        if first is not None:
            raise first
        return out

    # -- stepping ---------------------------------------------------------------------------
    def step_async(self, actions: np.ndarray) -> None:
        self.waiting = True  # before sending: close() then drains what was sent
        for remote, (lo, hi) in zip(self.remotes, self.bounds, strict=True):
            self._post(remote, ("step", actions[lo:hi]))

    def step_wait(self) -> VecEnvStepReturn:
        try:
            results = self._gather(self.remotes)
        finally:
            self.waiting = False
        obs, rews, dones, infos, reset_infos = zip(*results, strict=True)
        self.reset_infos = [i for part in reset_infos for i in part]
        flat_infos = [i for part in infos for i in part]
        return (
            _concat(obs, self.observation_space),
            np.concatenate(rews),
            np.concatenate(dones),
            flat_infos,
        )

    def reset(self) -> VecEnvObs:
        for remote, (lo, hi) in zip(self.remotes, self.bounds, strict=True):
            self._post(remote, ("reset", (self._seeds[lo:hi], self._options[lo:hi])))
        results = self._gather(self.remotes)
        obs, reset_infos = zip(*results, strict=True)
        self.reset_infos = [i for part in reset_infos for i in part]
        self._reset_seeds()
        self._reset_options()
        return _concat(obs, self.observation_space)

    def close(self) -> None:
        """Stop the workers (joined, terminated after 10 s) and close the main shard's envs;
        a worker that already died is fine."""
        if self.closed:
            return
        self.closed = True
        if self.waiting:
            self.waiting = False
            for remote in self.remotes:
                try:
                    remote.recv()
                except (EOFError, OSError, IndexError):
                    pass
        for remote in self.remotes:
            try:
                remote.send(("close", None))
            except (BrokenPipeError, OSError):
                pass
        for proc in self.processes:
            proc.join(timeout=10.0)
            if proc.is_alive():
                proc.terminate()
                proc.join()
        for remote in self.remotes:
            remote.close()

    # -- attributes and methods, routed to the shards holding the envs ------------------------
    def _routes(self, indices: VecEnvIndices) -> list[tuple[Any, list[int]]]:
        """``(remote, local indices)`` per worker holding any of ``indices``, in env order."""
        routes: list[tuple[Any, list[int]]] = []
        for i in self._get_indices(indices):
            for remote, (lo, hi) in zip(self.remotes, self.bounds, strict=True):
                if lo <= i < hi:
                    if routes and routes[-1][0] is remote:
                        routes[-1][1].append(i - lo)
                    else:
                        routes.append((remote, [i - lo]))
                    break
        return routes

    def _ask(self, cmd: str, make: Callable[[list[int]], Any], indices: VecEnvIndices) -> list[Any]:
        routes = self._routes(indices)
        for remote, local in routes:
            self._post(remote, (cmd, make(local)))
        return [x for part in self._gather([r for r, _ in routes]) for x in part]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return self._ask("get_attr", lambda idx: (attr_name, idx), indices)

    def has_attr(self, attr_name: str) -> bool:
        for remote in self.remotes:
            self._post(remote, ("has_attr", attr_name))
        return all(self._gather(self.remotes))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        routes = self._routes(indices)
        for remote, local in routes:
            self._post(remote, ("set_attr", (attr_name, value, local)))
        self._gather([r for r, _ in routes])

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        return self._ask(
            "env_method", lambda idx: (method_name, method_args, method_kwargs, idx), indices
        )

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return self._ask("is_wrapped", lambda idx: (wrapper_class, idx), indices)

    def get_images(self) -> Sequence[np.ndarray | None]:
        for remote in self.remotes:
            self._post(remote, ("get_images", None))
        return [img for part in self._gather(self.remotes) for img in part]
