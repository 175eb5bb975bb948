"""The feedback-linearizing task-space law (8), (11)-(13): its kernel, the pseudo-inverse damping, the controller block."""
