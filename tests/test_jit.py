"""mobrob_gym/jit.py: kernels' on-disk caches are stamped by the whole package's source."""

from __future__ import annotations

from mobrob_gym.jit import _InTreeLocator, _UserDirLocator, package_stamp


def test_the_stamp_changes_with_any_kernel_module_and_only_those(tmp_path) -> None:
    (tmp_path / "a.py").write_text("from mobrob_gym.jit import kernel\nx = 1\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.py").write_text("from mobrob_gym.jit import inline_kernel\n")
    (tmp_path / "plain.py").write_text("z = 0\n")  # no kernels
    first = package_stamp.__wrapped__(tmp_path)
    assert package_stamp.__wrapped__(tmp_path) == first
    (tmp_path / "plain.py").write_text("z = 1\n")
    assert package_stamp.__wrapped__(tmp_path) == first  # nothing compiled changed
    (tmp_path / "sub" / "b.py").write_text("from mobrob_gym.jit import inline_kernel\n# y\n")
    assert package_stamp.__wrapped__(tmp_path) != first  # a callee's file, not the caller's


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
