"""The monitor commands (VAL's tradition): words at the start of a line that no statement starts with.

`here` is also a statement of the language; at the prompt it is the monitor's
(it declares a frame, usable by every later input and kept by `save`).
A line is a command when its first word is one of COMMANDS and the next
character is not `(` or `=` (a call or an assignment to a name so spelled).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from cosmos_lang.errors import CosmosError
from cosmos_lang.recording.recording import load_recording
from cosmos_lang.repl.help import COMMANDS, HELP, command_lines
from cosmos_lang.repl.state import ReplSession, where_text
from cosmos_lang.wording import counted

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


class Quit(Exception):
    """`quit` / `exit`: the session ends."""


@dataclass(frozen=True)
class Command:
    word: str
    argument: str


def command_of(text: str) -> Command | None:
    """The monitor command `text` is, or None if it is a statement of the language."""
    stripped = text.strip()
    match = re.match(r"([a-z]+)(.*)\Z", stripped, re.S)
    if match is None or match.group(1) not in COMMANDS:
        return None
    rest = match.group(2)
    if rest and not rest[0].isspace():
        return None
    if rest.strip()[:1] in ("(", "="):
        return None
    return Command(match.group(1), rest.strip())


def help_text() -> str:
    lines = ["monitor commands:", *command_lines()]
    lines += [
        "anything else is the task language: declarations (tool, frame, const, let, obstacle, fixture, proc, guard)",
        "and statements (move, go, approach, depart, wait, comply, if, while, repeat, print, expect), run at once.",
        "a line with an unclosed { continues on the next; Ctrl-C stops a motion or clears the line; Ctrl-D ends.",
    ]
    return "\n".join(lines)


def _need(argument: str, what: str, word: str) -> str:
    if not argument:
        raise CosmosError(f"`{word}` needs {what}", hint=f"e.g. `{word} {'p1' if what == 'a name' else 'session.cos'}`")
    return argument


def _not_another(session: ReplSession, path: Path) -> Path:
    """`path`, unless writing it would replace a file this session did not write (nothing is silently overwritten)."""
    if path.is_dir():
        raise CosmosError(f"{path} is a folder", hint="give a file name, e.g. `save session.cos`")
    if path.exists() and path.resolve() not in session.written:
        raise CosmosError(f"{path} exists, and this session did not write it", hint="give another name, or remove it first")
    return path


def _one_word(word: str, arg: str) -> None:
    if arg:
        raise CosmosError(f"`{word}` takes nothing after it, got {arg!r}", hint="`help` lists the commands")


def run_command(session: ReplSession, command: Command, write: Callable[[str], None], first_line: int | None = None) -> None:
    """Carry out a monitor command; user mistakes raise CosmosError (the loop shows them).

    `first_line`: the command's line, when the input's lines are numbered (a pipe).
    """
    word, arg = command.word, command.argument
    if word in ("quit", "exit", "where", "list", "reset"):
        _one_word(word, arg)
    if word in ("quit", "exit"):
        raise Quit()
    if word == "help":
        lines = [line for key, line in zip(HELP, command_lines()) if arg in COMMANDS and arg in key.replace(",", " ").split()]
        lines = lines if arg else [help_text()]
        if not lines:
            raise CosmosError(f"no monitor command is called {arg!r}", hint=f"the commands: {', '.join(COMMANDS)}")
        write("\n".join(lines))
    elif word == "where":
        write(where_text(session))
    elif word == "here":
        name = _need(arg, "a name", word)
        if not NAME.match(name):
            raise CosmosError(f"`here` needs a name, got {name!r}", hint="e.g. `here p1`")
        write(session.here(name, first_line))
    elif word == "list":
        names = session.names()
        if not names:
            write("nothing declared yet")
        for kind in sorted(names):
            write(f"{kind:<9} {', '.join(sorted(names[kind]))}")
    elif word == "show":
        name = _need(arg, "a name", word)
        text = session.show(name)
        if text is None:
            raise CosmosError(f"'{name}' is not declared in this session", hint="`list` shows the names")
        write(text)
    elif word == "reset":
        session.reset()
        write(where_text(session))
    elif word == "load":
        path = _need(arg, "a file", word)
        added = session.load(path)
        write(f"loaded {counted(added, 'declaration')} from {path}")
    elif word == "save":
        path = _not_another(session, Path(_need(arg, "a file", word)))
        path = session.save(path)
        session.written.add(path.resolve())
        write(f"saved the session to {path} (run it: cosmos run {path})")
        for warning in session.save_warnings():
            write(f"note: {warning}")
    elif word == "record":
        path = _not_another(session, Path(_need(arg, "a file", word)))
        recording = session.recording()
        if recording is None:
            raise CosmosError("nothing has run yet: there is nothing to record")
        recording.save(path)
        session.written.add(path.resolve())
        check = load_recording(path)
        write(f"recorded {counted(check.ticks, 'tick')} ({check.time_s[-1] - check.time_s[0]:.2f} s) to {path}")
