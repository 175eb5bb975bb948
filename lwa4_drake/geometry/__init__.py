"""The scene's geometry: sphere obstacles in SceneGraph and the critical points of each link against each obstacle (Section 5)."""
