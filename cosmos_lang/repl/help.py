"""The monitor commands and what they do: one list for the REPL's `help` and `cosmos repl --help`.

Imports nothing, so that building the command line does not load the REPL.
"""

HELP = {
    "where": "the tool's pose (mm, deg), the joints (deg), the sensed wrench (N, N m)",
    "here NAME": "declare frame NAME at the tool's current pose (again: NAME moves there)",
    "list": "the declared names, by kind",
    "show NAME": "a name's value and its declaration",
    "reset": "the arm back at the session's start configuration",
    "load FILE": "add a program's tool, frames, obstacles, fixtures, procs and consts (not its motions)",
    "save FILE": "write the session as a program that `cosmos run` runs",
    "record FILE": "write the session's runs as a recording (.npz) for `cosmos replay` and `cosmos plot`",
    "help": "this list",
    "quit, exit": "end the session (also Ctrl-D)",
}
COMMANDS = ("where", "here", "list", "show", "reset", "load", "save", "record", "help", "quit", "exit")


def command_lines(indent: str = "  ") -> list[str]:
    width = max(len(k) for k in HELP)
    return [f"{indent}{k:<{width}}  {v}" for k, v in HELP.items()]
