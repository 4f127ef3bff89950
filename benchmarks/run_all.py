"""Run every benchmark (``benchmarks/bench_*.py``) and print their tables: ``make bench``.

Run::

    .venv/bin/python -m benchmarks.run_all            # every module's default (full) run
    .venv/bin/python -m benchmarks.run_all --quick    # passes --quick to the modules that take it
    .venv/bin/python -m benchmarks.run_all bench_env bench_mcl   # only these

Each module's ``main`` runs in this process, one after the other, with its own arguments
(``--quick`` only where the module's ``--help`` lists it); ``bench_memory`` runs its short
default here (100,000 steps; run it alone with ``--steps 1000000`` for the full check).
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


def modules() -> list[str]:
    """Names of the ``bench_*`` modules beside this file, sorted."""
    return sorted(m.name for m in pkgutil.iter_modules([str(HERE)]) if m.name.startswith("bench_"))


def _takes_quick(mod) -> bool:
    return "--quick" in inspect.getsource(mod)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="modules to run (default: all bench_*)")
    ap.add_argument("--quick", action="store_true", help="pass --quick where supported")
    args = ap.parse_args(argv)
    names = args.names or modules()
    failed = []
    for name in names:
        mod = importlib.import_module(f"benchmarks.{name}")
        if not hasattr(mod, "main"):
            continue
        extra = ["--quick"] if args.quick and _takes_quick(mod) else []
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
