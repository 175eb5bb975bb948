"""The controller: the trajectory source, the law (8), (11)-(13), the null-space objective (16)-(18) and the safety filter; each a LeafSystem (system.py) beside its compiled kernel (kernels.py)."""
