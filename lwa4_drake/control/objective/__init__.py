"""The null-space objective g of (16)-(18): distance weights, the compiled g and ġ, the objective block."""
