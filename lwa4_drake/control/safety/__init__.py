"""The safety filter: control-barrier rows and a prioritised QP (SPEC §7), its compiled solver, the filter block."""
