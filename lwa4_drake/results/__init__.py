"""What a run leaves behind: its folder, metrics.json, figures, the Meshcat replay, the system diagrams; all from the saved TimeSeries."""
