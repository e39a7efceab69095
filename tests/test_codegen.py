"""The compile cache under concurrency: threads compiling the same function at once."""

from __future__ import annotations

import threading

import casadi
import numpy as np
import pytest

from vitruvian._codegen import compiler, native_function


@pytest.mark.skipif(compiler() is None, reason="needs a C compiler")
def test_threads_compiling_the_same_function_at_once(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    x = casadi.SX.sym("x", 3)
    function = casadi.Function("vt_concurrent_test", [x], [casadi.sin(x) * casadi.sumsqr(x)])
    errors, results = [], []

    def work() -> None:
        try:
            native = native_function(function, optimisation="-O1")
            results.append((native.native, np.array(native(np.array([0.1, 0.2, 0.3]))[0])))
        except Exception as err:  # noqa: BLE001 - the test reports any failure
            errors.append(repr(err))

    threads = [threading.Thread(target=work) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    expected = np.array(function(np.array([0.1, 0.2, 0.3])).full())
    for native, value in results:
        assert native
        np.testing.assert_allclose(value, expected, rtol=1e-14)
    assert len(list((tmp_path / "vitruvian" / "codegen").glob("*.tmp"))) == 0
