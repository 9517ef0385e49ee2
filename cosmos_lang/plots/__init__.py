"""Pictures of recorded runs (matplotlib, headless)."""
