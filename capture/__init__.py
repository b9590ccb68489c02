"""gesturelab's capture layer: getting motion in."""
