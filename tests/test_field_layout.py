"""Fields are stored C-ordered whatever layout the user passes (kernels read a node's components together)."""
import numpy as np

import pnd


def test_fortran_and_transposed_inputs_are_stored_c_ordered():
    x = np.indices((4, 5, 6)).reshape(3, -1).T * 1e-2  # a transposed view: Fortran-ordered
    assert not x.flags.c_contiguous
    v = np.asfortranarray(np.arange(x.size, dtype=float).reshape(x.shape))
    g = pnd.Graph(3, pnd.Box(np.zeros(3), np.ones(3)))
    s = g.add_nodes("lattice", pnd.Solid, x=x, v=v, m=1.0)
    for name, given in (("x", x), ("v", v)):
        assert s[name].flags.c_contiguous, name
        np.testing.assert_array_equal(s[name], given)
        assert not np.shares_memory(s[name], given)
