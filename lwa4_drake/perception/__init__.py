"""The scene as a camera and a body tracker see it: frames at a rate, late, noisy,
sometimes lost; tracks predicted to the present; the margin their error needs.

tracker.py (the α-β filter of the constant-velocity Kalman filter's steady state, and the
analytic bound of its prediction error), observer.py (the block between the truth and the
control: the sensor, the tracks, the margins and the stale-view watchdog).
"""
