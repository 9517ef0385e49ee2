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


@pytest.mark.parametrize("word", ["where", "list", "reset", "quit", "exit"])
def test_commands_that_take_nothing_refuse_an_argument(word):
    with pytest.raises(CosmosError, match=f"`{word}` takes nothing after it, got 'now'"):
        run_command(None, Command(word, "now"), print)


def test_help_with_a_commands_name_gives_its_line_and_refuses_other_words():
    shown = []
    run_command(None, Command("help", "exit"), shown.append)
    run_command(None, Command("help", "here"), shown.append)
    assert [line.split()[0] for line in shown] == ["quit,", "here"] and "end the session" in shown[0]
    for word in ("NAME", "move"):
        with pytest.raises(CosmosError, match=f"no monitor command is called '{word}'"):
            run_command(None, Command("help", word), print)


def test_save_never_replaces_a_file_the_session_did_not_write(tmp_path):
    from cosmos_lang.repl.state import ReplSession

    session, shown = ReplSession(), []
    theirs = tmp_path / "theirs.cos"
    theirs.write_text("# someone's program\n")
    with pytest.raises(CosmosError, match="exists, and this session did not write it"):
        run_command(session, Command("save", str(theirs)), shown.append)
    assert theirs.read_text() == "# someone's program\n"
    with pytest.raises(CosmosError, match="is a folder"):
        run_command(session, Command("save", str(tmp_path)), shown.append)
    ours = tmp_path / "ours.cos"
    run_command(session, Command("save", str(ours)), shown.append)
    run_command(session, Command("save", str(ours)), shown.append)  # its own file: written again, with what came since
    assert shown == [f"saved the session to {ours} (run it: cosmos run {ours})"] * 2
