"""Reading inputs: prompt_toolkit on a terminal (history, completion, highlighting), plain lines otherwise.

An input is complete when every `{` is closed (outside strings and comments);
until then Enter continues it on a new line.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Callable

PROMPT = "cosmos> "
CONTINUATION = "   ...> "


def open_braces(text: str) -> int:
    """How many `{` are still open in `text` (strings and `#` comments do not count)."""
    depth = 0
    for line in text.splitlines():
        quoted = False
        for char in line:
            if char == '"':
                quoted = not quoted
            elif quoted:
                continue
            elif char == "#":
                break
            elif char == "{":
                depth += 1
            elif char == "}":
                depth -= 1
    return depth


def is_complete(text: str) -> bool:
    return open_braces(text) <= 0


def history_path() -> Path:
    return Path(os.environ.get("COSMOS_HISTORY") or Path.home() / ".cosmos_history")


class PlainReader:
    """Lines from a stream (a pipe, a file); a block runs over as many lines as it needs. No prompt.

    `first_line` is the line of the stream the last input started on (1-based), so that an error
    names the line of the file the input came from.
    """

    numbered = True  # its inputs' lines count through the whole stream

    def __init__(self, stream=None):
        self.stream = stream if stream is not None else sys.stdin
        self.first_line = 1
        self._lines_read = 0

    def read(self) -> str:
        """The next complete input; EOFError at the end of the stream."""
        text = ""
        while True:
            line = self.stream.readline()
            if not line:
                if text.strip():
                    return text
                raise EOFError
            self._lines_read += 1
            if not text.strip():  # blank lines before an input are not part of it
                text, self.first_line = "", self._lines_read
            text += line
            if is_complete(text):
                return text.rstrip("\n")


class PromptReader:
    """prompt_toolkit: multi-line blocks, history, completion of words and declared names, highlighting.

    Each input's lines count from 1 (`first_line` stays 1), as a person typed them.
    """

    numbered = False
    first_line = 1

    def __init__(self, names: Callable[[], list[str]]):
        from prompt_toolkit import PromptSession
        from prompt_toolkit.completion import WordCompleter
        from prompt_toolkit.history import FileHistory
        from prompt_toolkit.key_binding import KeyBindings
        from prompt_toolkit.lexers import PygmentsLexer

        from cosmos_lang.pygments_lexer import CosmosLexer

        bindings = KeyBindings()

        @bindings.add("enter")
        def _enter(event) -> None:
            buffer = event.current_buffer
            if is_complete(buffer.text):
                buffer.validate_and_handle()
            else:
                buffer.insert_text("\n")

        try:
            history = FileHistory(str(history_path()))
        except OSError:
            history = None
        self.session = PromptSession(
            multiline=True,
            key_bindings=bindings,
            prompt_continuation=lambda width, line, wrap: CONTINUATION,
            history=history,
            completer=WordCompleter(names, sentence=False, match_middle=False),
            complete_while_typing=False,  # Tab completes; typing stays undisturbed
            lexer=PygmentsLexer(CosmosLexer),
        )

    def read(self) -> str:
        """The next input; KeyboardInterrupt for Ctrl-C (the line is dropped), EOFError for Ctrl-D."""
        return self.session.prompt(PROMPT)


def words(session) -> list[str]:
    """What Tab completes: the language's words, the predefined names, the monitor commands, declared names."""
    from cosmos_lang.lang.builtins import BUILTINS
    from cosmos_lang.lang.parsing import keywords
    from cosmos_lang.repl.commands import COMMANDS
    params = session.program.robot.model()
    predefined = ["world", "pi", *BUILTINS, *params.configurations_rad, *params.tools]
    declared = [n for names in session.names().values() for n in names]
    return sorted(set(keywords()) | set(predefined) | set(COMMANDS) | set(declared))


def make_reader(session, interactive: bool | None = None):
    """prompt_toolkit on a terminal, plain lines when stdin is not one."""
    if interactive is None:
        interactive = sys.stdin.isatty() and sys.stdout.isatty()
    if interactive:
        return PromptReader(lambda: words(session))
    return PlainReader()
