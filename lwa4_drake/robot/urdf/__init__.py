"""Package data: the LWA4 URDF (the top-level urdf/ folder links here)."""
