"""mobrob_gym/jit.py: kernels' on-disk caches are stamped by the whole package's source."""

from __future__ import annotations

from mobrob_gym.jit import _InTreeLocator, _UserDirLocator, package_stamp


def test_the_stamp_changes_with_any_file_of_the_package(tmp_path) -> None:
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.py").write_text("y = 2\n")
    first = package_stamp.__wrapped__(tmp_path)
    assert package_stamp.__wrapped__(tmp_path) == first
    (tmp_path / "sub" / "b.py").write_text("y = 3\n")  # a callee's file, not the caller's
    assert package_stamp.__wrapped__(tmp_path) != first


def test_package_kernels_use_the_package_stamp_and_others_do_not() -> None:
    import numba

    from mobrob_gym.localisation.mcl_fused import mcl_step
    from mobrob_gym.world.contact import contact_substep

    for fn in (mcl_step, contact_substep):
        locator = fn._cache._impl._locator
        assert isinstance(locator, _InTreeLocator | _UserDirLocator)
        assert locator.get_source_stamp() == package_stamp()

    @numba.njit(cache=True)
    def outside(x):  # a function of this test file: numba's own locator
        return x + 1

    assert not isinstance(outside._cache._impl._locator, _InTreeLocator | _UserDirLocator)
