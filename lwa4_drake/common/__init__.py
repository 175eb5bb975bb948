"""Below every idea: user errors, atomic writes, names, guarded YAML input, the
compiled-kernel (numba) policy, small dense linear algebra, Drake cache-entry helpers, one
BLAS thread a process."""
