"""The ``divergence`` crate on float64 NumPy arrays (the functions are the native ones; their docstrings give each
formula and the paper's equation).

Diagonal Gaussians are given as ``(mean_p, std_p, mean_q, std_q)``: 1-D arrays are one pair (a float comes back),
2-D arrays one pair per row (an array comes back). Each ``*_grad`` function returns one gradient per argument, in
argument order, each shaped like its argument. Errors of the crate (shapes, non-finite entries, σ ≤ 0, unknown
kernels) raise ``ValueError`` with the crate's message.
"""

from ._native import divergence as _d

kl = _d.kl
kl_grad = _d.kl_grad
kl_asymmetry = _d.kl_asymmetry
kl_asymmetry_grad = _d.kl_asymmetry_grad
theorem1_bound = _d.theorem1_bound
theorem1_bound_grad = _d.theorem1_bound_grad
cim_squared = _d.cim_squared
cim_squared_grad = _d.cim_squared_grad
cim = _d.cim
#: Kernel names accepted by ``cim_squared`` (those of ``cim.kernel`` on the command line).
KERNELS = tuple(_d.KERNELS)
#: The highest Taylor order ``order`` may be.
MAX_TAYLOR_ORDER = _d.MAX_TAYLOR_ORDER

__all__ = [
    "KERNELS",
    "MAX_TAYLOR_ORDER",
    "cim",
    "cim_squared",
    "cim_squared_grad",
    "kl",
    "kl_asymmetry",
    "kl_asymmetry_grad",
    "kl_grad",
    "theorem1_bound",
    "theorem1_bound_grad",
]
