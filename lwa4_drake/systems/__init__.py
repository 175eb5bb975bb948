"""Drake LeafSystems of the paper's control diagram."""
