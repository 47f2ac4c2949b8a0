"""Open (permeable) boundaries: markers, buffer particles, inlet profiles."""
