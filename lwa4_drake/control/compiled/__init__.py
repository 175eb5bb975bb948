"""The controller as one block: the objective, the law and the filter in one compiled call a
tick (control.runtime: compiled)."""
