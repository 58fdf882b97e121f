"""
The numba decorators of the package: cached, GIL released, no fastmath, no reference counting.

fastmath stays off: the contact laws have branches on the sign of the deflection and NaN
checks that fastmath would remove.

Cache: numba keys a cached function on its own source file only, so a kernel that calls a
function from another file (the stepper calls the right-hand side) would keep running a stale
compiled copy after that other file changed. The cache therefore lives in a directory named by
a hash of all kernel sources: any change to any kernel starts a fresh cache.
"""

import hashlib
import os
from pathlib import Path

import numba
from numba.core import config


def _sources_hash() -> str:
    digest = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob('*.py')):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _cache_dir() -> str:
    base = os.environ.get('NUMBA_CACHE_DIR') or os.path.join(
        os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache'),
        'reb_ros', 'numba')
    return os.path.join(base, f'kernels-{_sources_hash()}')


config.CACHE_DIR = _cache_dir()

# _nrt=False: no reference counting in the kernels. They allocate nothing (every array
# comes from the caller, which holds it for the call), and with it every array a function
# binds (an argument, a NamedTuple member, an inlined callee's argument) costs an atomic
# increment and decrement that LLVM does not remove where the function branches: measured
# on the right-hand side split into contact families, 115 such pairs per evaluation and an
# ER16K RK4 step 16 % slower than the one-function right-hand side; with _nrt=False none.
jit = numba.njit(cache=True, nogil=True, fastmath=False, error_model='numpy', _nrt=False)

# The same, inlined into every caller at numba IR level: for the pieces of a kernel split out
# for reading (one contact family, one contact), so that the split adds no call (a call that
# LLVM does not inline passes every array of a NamedTuple argument as separate machine
# arguments).
inline = numba.njit(cache=True, nogil=True, fastmath=False, error_model='numpy', _nrt=False,
                    inline='always')
