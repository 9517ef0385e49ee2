"""Monitor commands (cosmos_lang/repl/commands.py): which lines are commands, and their help."""

from __future__ import annotations

import pytest

from cosmos_lang.errors import CosmosError
from cosmos_lang.repl.commands import (
    COMMANDS,
    HELP,
    Command,
    Quit,
    command_of,
    help_text,
    run_command,
)


@pytest.mark.parametrize("text, expected", [
    ("where", Command("where", "")),
    ("  here p1  ", Command("here", "p1")),
    ("save out/session.cos", Command("save", "out/session.cos")),
    ("quit", Command("quit", "")),
])
def test_command_lines(text, expected):
    assert command_of(text) == expected


@pytest.mark.parametrize("text", ["move to a", "whereabouts", "show(3 mm)", "list = 2", "here(1)", "frame here2 = world", "Where"])
def test_statements_are_not_commands(text):
    assert command_of(text) is None


def test_help_lists_every_command():
    text = help_text()
    listed = {word for key in HELP for word in key.replace(",", " ").split() if word.islower()}
    assert listed == set(COMMANDS)
    for word in COMMANDS:
        assert word in text


def test_commands_that_need_an_argument_say_so_and_quit_quits():
    for word in ("here", "show", "load", "save", "record"):
        with pytest.raises(CosmosError, match=f"`{word}` needs"):
            run_command(None, Command(word, ""), print)
    with pytest.raises(Quit):
        run_command(None, Command("exit", ""), print)
