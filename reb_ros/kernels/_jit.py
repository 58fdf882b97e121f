"""
The one numba decorator of the package: cached, GIL released, no fastmath.

fastmath stays off: the contact laws have branches on the sign of the deflection and NaN
checks that fastmath would remove.
"""

import numba

jit = numba.njit(cache=True, nogil=True, fastmath=False, error_model='numpy')
