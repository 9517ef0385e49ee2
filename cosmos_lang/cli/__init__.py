"""The `cosmos` command line."""
