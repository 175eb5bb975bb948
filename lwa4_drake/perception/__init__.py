"""The scene as a camera and a body tracker see it: frames at a rate, late, noisy,
sometimes lost; tracks predicted to the present; the margin their error needs.

camera.py (the frames: captured at a rate, noisy, lost, late), tracker.py (the α-β filter
of the constant-velocity Kalman filter's steady state, and the analytic bound of its
prediction error), observer.py (the block between the camera and the control: the tracks,
the margins and the stale-view watchdog), fused_view.py (a face camera's tracks with the
body camera's).
"""
