"""Run every benchmark (``benchmarks/bench_*.py``) and print their tables: ``make bench``.

Run::

    .venv/bin/python -m benchmarks.run_all            # every module's default (full) run
    .venv/bin/python -m benchmarks.run_all --quick    # passes --quick to the modules that take it
    .venv/bin/python -m benchmarks.run_all bench_env bench_mcl   # only these

Each module's ``main`` runs in this process, one after the other, with its own arguments
(``--quick`` only where the module's ``--help`` lists it); ``bench_memory`` runs its short
default here (100,000 steps; run it alone with ``--steps 1000000`` for the full check).

The env: the modules that measure one env id take ``--env-id``, default
``mobrob_gym/PathFollow-v1`` here (the default world), whatever the module's own default:
``bench_env`` (its default row; the per-vehicle/localiser rows stay on its own id),
``bench_memory``, ``bench_calibration``, and ``bench_ppo`` (with that id's PPO config,
:func:`agents.cli_parser.default_ppo_config`). ``--env-id mobrob_gym/PathFollow-v0`` gives
the v0 runs that ``BENCHMARKS.md``'s v0 figures come from. The modules that compare v0 with v1
themselves (``bench_import``, ``bench_env --compare-v1``), or report on v0 by design
(``bench_localisation``'s tracking on v0 beside its v1 global and kidnap runs,
``bench_baselines``, ``bench_jit``), are left as they are::

    .venv/bin/python -m benchmarks.run_all --quick --env-id mobrob_gym/PathFollow-v0
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import pkgutil
import sys
import time
from collections.abc import Sequence
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_ENV_ID = "mobrob_gym/PathFollow-v1"
#: the modules that take ``--env-id`` (one env id measured), given the run's env id
ENV_ID_MODULES = ("bench_calibration", "bench_env", "bench_memory", "bench_ppo")


def modules() -> list[str]:
    """Names of the ``bench_*`` modules beside this file, sorted."""
    return sorted(m.name for m in pkgutil.iter_modules([str(HERE)]) if m.name.startswith("bench_"))


def _takes_quick(mod) -> bool:
    return "--quick" in inspect.getsource(mod)


def module_args(name: str, mod, *, quick: bool, env_id: str) -> list[str]:
    """The arguments ``name``'s ``main`` gets: ``--quick`` where it takes it, ``--env-id``
    (and, for ``bench_ppo``, that id's PPO config) for :data:`ENV_ID_MODULES`."""
    extra = ["--quick"] if quick and _takes_quick(mod) else []
    if name in ENV_ID_MODULES:
        extra += ["--env-id", env_id]
        if name == "bench_ppo":
            from agents.cli_parser import default_ppo_config

            extra += ["--config", default_ppo_config(env_id)]
    return extra


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="modules to run (default: all bench_*)")
    ap.add_argument("--quick", action="store_true", help="pass --quick where supported")
    ap.add_argument(
        "--env-id",
        default=DEFAULT_ENV_ID,
        help=f"env id of the modules that measure one ({', '.join(ENV_ID_MODULES)}; "
        f"default {DEFAULT_ENV_ID})",
    )
    args = ap.parse_args(argv)
    names = args.names or modules()
    failed = []
    for name in names:
        mod = importlib.import_module(f"benchmarks.{name}")
        if not hasattr(mod, "main"):
            continue
        extra = module_args(name, mod, quick=args.quick, env_id=args.env_id)
        print(f"\n{'=' * 100}\n{name} {' '.join(extra)}\n{'=' * 100}", flush=True)
        t0 = time.perf_counter()
        saved = sys.argv
        sys.argv = [f"benchmarks.{name}", *extra]
        try:
            params = inspect.signature(mod.main).parameters
            mod.main(extra) if params else mod.main()
        except SystemExit as exc:  # argparse errors, explicit exits
            if exc.code not in (0, None):
                failed.append(name)
        except Exception as exc:  # keep going: one broken benchmark must not hide the rest
            print(f"{name} failed: {type(exc).__name__}: {exc}")
            failed.append(name)
        finally:
            sys.argv = saved
        print(f"({name}: {time.perf_counter() - t0:.0f} s)", flush=True)
    if failed:
        print(f"\nfailed: {', '.join(failed)}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
