"""Package data: the LWA4 URDF (installed as lwa4_drake.urdf)."""
