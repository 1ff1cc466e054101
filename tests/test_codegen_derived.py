"""Derived functions loaded by a hash of their inputs: a warm run skips deriving them, and any change of the
inputs, or an entry that fails its checksums, derives and compiles again."""

import shutil

import casadi as ca
import numpy as np
import pytest

from auvsym.codegen.background import BackgroundBuild, background_builds, wait_for_build
from auvsym.codegen.build import generate_c
from auvsym.codegen.derived import compile_derived


def _derive(tag: float, calls: list):
    def build():
        calls.append(tag)
        x = ca.SX.sym("x", 2)
        f = ca.sin(x[0]) * tag + x[1] ** 2
        return [ca.Function(f"derived_{int(tag * 100)}_grad", [x], [ca.gradient(f, x)]),
                ca.Function(f"derived_{int(tag * 100)}_hess", [x], [ca.hessian(f, x)[0]])]

    return build


def test_a_second_call_loads_the_libraries_without_deriving(tmp_path, monkeypatch):
    monkeypatch.setenv("AUVSYM_CACHE_DIR", str(tmp_path))
    calls = []
    first = compile_derived(["inputs A"], _derive(1.5, calls))
    second = compile_derived(["inputs A"], _derive(1.5, calls))
    assert calls == [1.5]  # derived once
    assert [f.class_name() for f in second] == ["External", "External"]
    assert [f.name() for f in second] == [f.name() for f in first]
    point = np.array([0.4, -2.0])
    for a, b, exact in zip(first, second, _derive(1.5, [])(), strict=True):
        np.testing.assert_array_equal(np.array(a(point)), np.array(b(point)))
        np.testing.assert_allclose(np.array(b(point)), np.array(exact(point)), rtol=1e-15)


def test_other_inputs_or_flags_derive_again(tmp_path, monkeypatch):
    monkeypatch.setenv("AUVSYM_CACHE_DIR", str(tmp_path))
    calls = []
    compile_derived(["inputs A"], _derive(1.5, calls))
    compile_derived(["inputs B"], _derive(2.5, calls))
    compile_derived(["inputs A"], _derive(1.5, calls), flags=("-O1", "-fPIC", "-shared"))
    assert calls == [1.5, 2.5, 1.5]


def test_an_entry_that_is_gone_or_corrupt_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("AUVSYM_CACHE_DIR", str(tmp_path))
    calls = []
    compile_derived(["inputs A"], _derive(1.5, calls))
    libraries = sorted(tmp_path.rglob("library.so"))
    assert len(libraries) == 2
    libraries[0].write_bytes(b"not a library")  # fails its checksum
    shutil.rmtree(libraries[1].parent)
    again = compile_derived(["inputs A"], _derive(1.5, calls))
    assert calls == [1.5, 1.5]
    assert [f.class_name() for f in again] == ["External", "External"]
    assert compile_derived(["inputs A"], _derive(1.5, calls)) and calls == [1.5, 1.5]


def test_no_index_while_the_libraries_are_built_in_the_background(tmp_path, monkeypatch):
    monkeypatch.setenv("AUVSYM_CACHE_DIR", str(tmp_path))
    calls = []
    with background_builds(), pytest.warns(BackgroundBuild):
        now = compile_derived(["inputs C"], _derive(3.5, calls))
    assert [f.class_name() for f in now] == ["SXFunction", "SXFunction"]  # the virtual machine this time
    assert not list((tmp_path / "derived").glob("*.json"))  # the next run derives (and finds the libraries)
    for function in _derive(3.5, [])():
        assert wait_for_build(generate_c(function), timeout=120) is not None
    later = compile_derived(["inputs C"], _derive(3.5, calls))
    assert calls == [3.5, 3.5] and [f.class_name() for f in later] == ["External", "External"]
    assert len(list((tmp_path / "derived").glob("*.json"))) == 1
