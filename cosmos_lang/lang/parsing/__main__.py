"""`python -m cosmos_lang.lang.parsing`: rewrite the parser's tables after an edit of the grammar (tables.py)."""

from cosmos_lang.lang.parsing.tables import write

print(f"wrote {write()}")
