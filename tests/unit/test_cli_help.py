"""Every option of every ``arcloc`` command has help text, and --help shows the defaults."""

from __future__ import annotations

import argparse

import pytest

from sim.cli.app import build_parser, main
from sim.cli.help_format import ArclocHelpFormatter
from sim.versions import package_version


def all_parsers(parser: argparse.ArgumentParser, path: str = "arcloc"):
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from all_parsers(sub, f"{path} {name}")


def test_every_option_of_every_command_has_help():
    missing = [f"{path} {'/'.join(a.option_strings) or a.dest}"
               for path, parser in all_parsers(build_parser()) for a in parser._actions
               if not isinstance(a, argparse._SubParsersAction | argparse._HelpAction)
               and not (a.help and a.help.strip() and a.help != argparse.SUPPRESS)]
    assert not missing, f"options without help: {', '.join(missing)}"


def test_every_parser_shows_defaults():
    parsers = list(all_parsers(build_parser()))
    assert len(parsers) > 8
    for path, parser in parsers:
        assert parser.formatter_class is ArclocHelpFormatter, path


def test_help_shows_a_default_the_text_did_not_mention(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["run", "--help"])
    assert exit_.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "run seed" in text and "(default: 0)" in text
    assert "(default: None)" not in text and "(default: False)" not in text
    assert "(default: [])" not in text


def test_a_percent_in_a_default_is_shown_literally():
    parser = argparse.ArgumentParser(formatter_class=ArclocHelpFormatter)
    parser.add_argument("--fmt", default="%d%%", help="a format")
    assert "(default: %d%%)" in parser.format_help()


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"arcloc {package_version('arcloc')}"
