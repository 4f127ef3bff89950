"""What ``gym.make`` + ``reset`` + ``step`` import: no heavy package beyond the ones numba loads.

The import cost itself is a figure for ``benchmarks/bench_import.py`` (no timed assertions
here); this checks the cause it depends on: scipy's sub-packages (``stats``, ``interpolate``,
``ndimage``, ``spatial``, ...), pygame and matplotlib stay out of the default envs' path.
numba itself imports ``scipy`` and ``scipy.linalg`` (its BLAS check, when it loads its first
kernel), so those two are allowed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

# what numba brings in by itself (numba.np.arraymath -> numba.np.linalg.ensure_blas)
NUMBA_SCIPY = {"scipy", "scipy.linalg", "scipy._lib", "scipy.__config__", "scipy.version",
               "scipy._distributor_init", "scipy._cyutility"}  # fmt: skip

_PROBE = """
import json, sys
import numpy as np, gymnasium as gym, mobrob_gym
for env_id in ("mobrob_gym/PathFollow-v0", "mobrob_gym/PathFollow-v1"):
    env = gym.make(env_id, disable_env_checker=True)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(3):
        env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
    env.close()
mods = sorted({".".join(m.split(".")[:2]) for m in sys.modules
               if m.split(".")[0] in ("scipy", "pygame", "matplotlib", "torch")})
print(json.dumps(mods))
"""


def test_make_reset_step_import_no_heavy_package() -> None:
    env = {**os.environ, "MOBROB_GYM_QUIET_JIT": "1"}
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", _PROBE],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert out.returncode == 0, out.stderr
    mods = set(json.loads(out.stdout.strip().splitlines()[-1]))
    assert mods - NUMBA_SCIPY == set(), f"heavy imports on the make/reset/step path: {mods}"


def test_the_quantile_matches_scipy() -> None:
    """kld.upper_quantile (the standard library's NormalDist) agrees with scipy.stats."""
    from scipy.stats import norm

    from mobrob_gym.localisation.kld import upper_quantile

    for delta in (1e-9, 1e-6, 1e-3, 0.01, 0.05, 0.1, 0.5):
        assert abs(upper_quantile.__wrapped__(delta) - float(norm.ppf(1.0 - delta))) < 1e-12
    assert upper_quantile.__wrapped__(0.01) == float(norm.ppf(0.99))  # the default: exact
