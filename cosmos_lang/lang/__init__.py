"""The COSMOS task language: source text -> syntax tree -> checked program -> plan."""
