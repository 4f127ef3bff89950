"""Ground friction field: base value, patches, precedence, vectorised lookup, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobrob_gym.world import CirclePatch, Ground, RectPatch


def test_mu_at_patches_and_precedence():
    g = Ground(
        mu=0.8,
        patches=(RectPatch(0.0, 0.0, 2.0, 1.0, mu=0.3), CirclePatch(1.0, 0.5, 0.2, mu=0.05)),
    )
    assert g.mu_at(-1.0, -1.0) == 0.8
    assert g.mu_at(0.2, 0.2) == 0.3
    assert g.mu_at(1.0, 0.5) == 0.05  # later patch wins
    assert g.mu_at(1.0, 0.69) == 0.05
    assert g.mu_at(1.0, 0.71) == 0.3
    assert not g.uniform and Ground().uniform


def test_vectorised_equals_scalar():
    rng = np.random.default_rng(1)
    g = Ground(mu=0.7, patches=(CirclePatch(0, 0, 1.0, 0.1), RectPatch(-0.5, -2, 0.5, 2, 0.4)))
    pts = rng.uniform(-2, 2, size=(500, 2))
    np.testing.assert_array_equal(g.mu_at_points(pts), [g.mu_at(x, y) for x, y in pts])


@pytest.mark.parametrize(
    ("factory", "match"),
    [
        (lambda: Ground(mu=-0.1), r"ground.mu must be >= 0 \[-\], got -0.1"),
        (lambda: Ground(mu=math.nan), r"ground.mu must be >= 0 \[-\], got nan"),
        (lambda: CirclePatch(0, 0, -1.0, 0.1), r"patch.radius must be > 0 \[m\], got -1.0"),
        (lambda: CirclePatch(0, 0, 1.0, -0.2), r"patch.mu must be >= 0 \[-\], got -0.2"),
        (lambda: RectPatch(1, 0, 0, 1, 0.2), r"xmin < xmax"),
        (lambda: RectPatch(0, 0, 1, math.nan, 0.2), r"patch.ymax must be a finite number \[m\]"),
        (lambda: Ground(patches=("ice",)), r"CirclePatch/RectPatch"),
    ],
)
def test_invalid_raise(factory, match):
    with pytest.raises(ValueError, match=match):
        factory()


def test_patches_from_plain_sequences_and_mappings():
    g = Ground(mu=0.9, patches=((1.0, 1.0, 0.5, 0.1), [0, 0, 1, 1, 0.4], {"x": 3, "y": 3,
               "radius": 1, "mu": 0.2}))  # fmt: skip
    assert isinstance(g.patches[0], CirclePatch) and isinstance(g.patches[1], RectPatch)
    assert g.mu_at(1.0, 1.2) == 0.1 and g.mu_at(0.2, 0.2) == 0.4 and g.mu_at(3.5, 3) == 0.2
    with pytest.raises(ValueError, match="radius"):
        Ground(patches=({"x": 0, "y": 0, "radiu": 1, "mu": 0.1},))
