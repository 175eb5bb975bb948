"""The seated person the arm serves: dimensions, an articulated body of capsules, its motion, its Drake source, the ISO/TS 15066 separation monitor.

anthropometry.py (a cited table of body dimensions), body.py (the body's parts on a
tree of revolute joints, with exact velocities and accelerations), kernels.py (its
compiled kinematics), motions.py (prescribed keyframe motions under a speed bound),
motion_source.py (the SceneGraph geometry source that poses the parts),
separation_monitor.py (speed-and-separation monitoring of a logged run).
"""
