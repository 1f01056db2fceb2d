"""The zygote starts numba without scipy.linalg (mfi_bringup.zygote.start_numba): the BLAS check
still says yes, and a kernel that needs BLAS still gets it (scipy.linalg imported then); and
without coverage unless coverage is already imported (a measurement running), coverage staying
importable."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.core

PROBE = textwrap.dedent("""
    import json, sys
    import numpy as np
    from mfi_bringup.zygote import start_numba
    start_numba()
    import numba
    from numba.np import arraymath, linalg
    out = {'scipy_after_start': 'scipy.linalg' in sys.modules, 'have_blas': arraymath._HAVE_BLAS,
           'check_restored': arraymath.ensure_blas is linalg.ensure_blas}
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(4, 3)), rng.normal(size=(3, 5))
    dot = numba.njit(lambda x, y: np.dot(x, y))  # BLAS through scipy's cython_blas
    corr = numba.njit(lambda x, y: np.correlate(x, y))  # the function the check decides for
    out['dot_err'] = float(np.max(np.abs(dot(a, b) - a @ b)))
    x, y = rng.normal(size=7), rng.normal(size=7)
    out['corr_err'] = float(np.max(np.abs(corr(x, y) - np.correlate(x, y))))
    out['scipy_after_dot'] = 'scipy.linalg' in sys.modules
    print(json.dumps(out))
""")


def test_numba_starts_without_scipy_linalg_and_blas_still_works() -> None:
    run = subprocess.run([sys.executable, '-c', PROBE], capture_output=True, text=True,
                         timeout=300, check=False)
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out['scipy_after_start'] is False  # the 0.26-0.4 s import is not paid at start
    assert out['have_blas'] is True and out['check_restored'] is True
    assert out['dot_err'] < 1e-12 and out['corr_err'] < 1e-12
    assert out['scipy_after_dot'] is True  # the real BLAS use imported it


COVERAGE_PROBE = textwrap.dedent("""
    import json, sys
    if sys.argv[1] == 'measuring':
        import coverage
    from mfi_bringup.zygote import start_numba
    start_numba()
    from numba.misc import coverage_support
    out = {'numba_sees_coverage': coverage_support.coverage_available}
    import coverage
    out['importable_after'] = hasattr(coverage, 'Coverage')
    print(json.dumps(out))
""")


@pytest.mark.parametrize(('state', 'seen'), [('idle', False), ('measuring', True)])
def test_numba_starts_without_coverage_unless_it_is_imported(state: str, seen: bool) -> None:
    env = {k: v for k, v in os.environ.items() if k != 'COVERAGE_PROCESS_START'}  # 'idle'
    run = subprocess.run([sys.executable, '-c', COVERAGE_PROBE, state], capture_output=True,
                         text=True, timeout=300, check=False, env=env)
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out == {'numba_sees_coverage': seen, 'importable_after': True}


MODULE_MAP_PROBE = textwrap.dedent("""
    import inspect, json, os, sys
    from mfi_bringup import zygote
    import numpy, json.decoder, email.message  # modules loaded before the fill
    if sys.argv[1] == 'filled':
        zygote.fill_module_map()
    import decimal  # one loaded after it (a child's own import)
    calls = []
    realpath = os.path.realpath
    os.path.realpath = lambda p, *a, **k: calls.append(p) or realpath(p, *a, **k)
    inspect.getmodule(compile('', '<a caller file never mapped>', 'exec'))  # rclpy's lookup
    os.path.realpath = realpath
    print(json.dumps({'resolved': len(calls), 'modules': len(sys.modules),
                      'decimal': any('decimal' in c for c in calls)}))
""")


def test_fill_module_map_leaves_a_child_only_its_own_modules_to_map() -> None:
    # inspect.getmodule, as rclpy's logger calls it at a node's first line, takes a realpath of
    # every module not mapped yet: after the zygote's fill only of those imported since.
    out = {}
    for state in ('empty', 'filled'):
        run = subprocess.run([sys.executable, '-c', MODULE_MAP_PROBE, state],
                             capture_output=True, text=True, timeout=300, check=False)
        assert run.returncode == 0, run.stderr[-3000:]
        out[state] = json.loads(run.stdout.strip().splitlines()[-1])
    assert out['empty']['resolved'] > 100  # numpy's modules and the rest
    assert out['filled']['decimal'] and out['empty']['decimal']
    assert out['filled']['resolved'] <= 2 * 4  # decimal and its few new modules (2 paths each)
