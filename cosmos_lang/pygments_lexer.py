"""A Pygments lexer for COSMOS task programs (.cos), registered as the ``cosmos`` lexer.

It follows the terminals of grammar/cosmos.lark: numbers with their units, names,
strings, comments and the language's words. Keywords are highlighted wherever they
appear, although the parser's contextual lexer reads some as names (``d: length``).

Token types: a number is Number and its unit Keyword.Type; shapes (box, ...) are
Name.Class; builtin functions are Name.Builtin where called; predefined values
(world, pi, qn, ...) are Name.Builtin.Pseudo; axis names (x, rz, ...) are plain Name.
"""

from __future__ import annotations

from pygments.lexer import RegexLexer, bygroups, default, words
from pygments.token import (
    Comment,
    Keyword,
    Name,
    Number,
    Operator,
    Punctuation,
    String,
    Whitespace,
)

__all__ = ["CosmosLexer"]

# The grammar's UNIT terminal: longer units first, so that "N m" is not read as "N" then
# a name "m"; a unit must not run on into a name or a "^", nor into "/" and a letter
# ("mm/s" is one unit, "6 mm/2" is 6 mm divided by 2).
UNIT = (
    r"(N[ \t]+m|mm/s\^3|cm/s\^3|m/s\^3|deg/s\^3|rad/s\^3|mm/s\^2|cm/s\^2|m/s\^2|deg/s\^2|rad/s\^2|mm/s|cm/s|m/s|deg/s|rad/s"
    r"|/s\^2|/s|mm|cm|m|deg|rad|N|ms|s|Hz|kg)(?![A-Za-z0-9_^]|/[A-Za-z^])"
)
NUMBER = r"(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?"
IDENTIFIER = r"[A-Za-z_][A-Za-z0-9_]*"

# The grammar's words, grouped as in grammar/cosmos.lark. "proc" is a declaration too,
# lexed on its own because the procedure's name follows it.
DECLARATIONS = ("const", "let", "frame", "obstacle", "fixture")
KEYWORDS = (
    # setup
    "robot", "tool", "start", "at", "rates", "servo", "parameters",
    "gains", "bandwidth", "ratio", "stiffness", "damping", "rotation",
    # objects
    "size", "radius", "length", "height", "influence", "repel", "moving", "velocity", "path", "friction",
    # tolerances
    "vary", "uniform", "normal",
    # procedures
    "include",
    # motion
    "move", "go", "joints", "approach", "depart", "wait", "here", "to", "by", "in", "through", "arc", "via",
    "speed", "accel", "jerk", "turn", "profile", "blend", "defaults", "until", "as", "timeout",
    # compliance
    "comply", "on", "with", "force", "moment", "limit", "hold", "deviation",
    # supervision, checks and control flow
    "guard", "expect", "if", "else", "while", "repeat", "break", "continue", "print", "stop",
    # expressions
    "or", "and", "not", "distance", "angle", "contact", "clearance", "position",
)
SHAPES = ("box", "cylinder", "cone", "sphere")
BUILTINS = (
    "trans", "rotx", "roty", "rotz", "rpy", "rot", "quat", "joints", "inverse",
    "min", "max", "abs", "sqrt", "sin", "cos", "tan", "atan2",
)
# "tool" is also a predefined frame, but it is lexed as the keyword it is in the grammar.
PREDEFINED = ("world", "pi", "qz", "qr", "qs", "qn", "qdown")


class CosmosLexer(RegexLexer):
    """Lexer for COSMOS task programs."""

    name = "COSMOS"
    aliases = ["cosmos", "cos"]
    filenames = ["*.cos"]
    mimetypes = ["text/x-cosmos"]

    tokens = {
        "root": [
            (r"\s+", Whitespace),
            (r"#[^\n]*", Comment.Single),
            (r'"[^"\n]*"', String),
            # The grammar lets any whitespace, even none, stand between a number and its unit.
            (rf"({NUMBER})([ \t]*){UNIT}", bygroups(Number, Whitespace, Keyword.Type)),
            (NUMBER, Number),
            (r"proc\b", Keyword.Declaration, "proc-name"),
            (words(DECLARATIONS, suffix=r"\b"), Keyword.Declaration),
            # Only a call is a builtin: "joints(...)" builds joint angles, "move joints to" is a keyword.
            (words(BUILTINS, suffix=r"(?=\s*\()"), Name.Builtin),
            (words(("true", "false"), suffix=r"\b"), Keyword.Constant),
            (words(KEYWORDS, suffix=r"\b"), Keyword),
            (words(SHAPES, suffix=r"\b"), Name.Class),
            (words(PREDEFINED, suffix=r"\b"), Name.Builtin.Pseudo),
            (IDENTIFIER, Name),
            (r"==|!=|<=|>=|[=<>+\-*/]", Operator),
            (r"[:,(){}]", Punctuation),
        ],
        "proc-name": [
            (r"\s+", Whitespace),
            (r"#[^\n]*", Comment.Single),
            (IDENTIFIER, Name.Function, "#pop"),
            default("#pop"),
        ],
    }
