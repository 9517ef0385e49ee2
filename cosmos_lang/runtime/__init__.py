"""Executing things on the plant with the controller's model in the loop."""
