"""Every option of every command has help text stating its default, and the
README's synopsis lists every option."""

import argparse
import re
from pathlib import Path

from hydrogas.cli import build_parser

README = Path(__file__).resolve().parents[1] / "README.md"


def _commands(parser, prefix=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _commands(sub, prefix + (name,))
    if prefix:
        yield " ".join(prefix), parser


def test_every_option_has_help_with_its_default():
    problems = []
    for command, parser in _commands(build_parser()):
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            name = "/".join(action.option_strings) or action.dest
            if not action.help:
                problems.append(f"{command} {name}: no help")
                continue
            text = action.help % {**vars(action), "prog": parser.prog}
            if action.required and action.option_strings:
                if "required" not in text:
                    problems.append(f"{command} {name}: required, and its help does not say so")
            elif action.required:
                continue
            elif action.default not in (None, False, argparse.SUPPRESS):
                shown = action.default if not isinstance(action.default, list) else ",".join(map(str, action.default))
                forms = {str(shown)} | ({f"{shown:g}"} if isinstance(shown, (int, float)) else set())
                if not any(form in text for form in forms):
                    problems.append(f"{command} {name}: help {text!r} does not state the default {action.default!r}")
            elif action.option_strings and "default" not in text and not isinstance(action, argparse._StoreTrueAction):
                problems.append(f"{command} {name}: help {text!r} does not say what happens without it")
            elif isinstance(action, argparse._StoreTrueAction) and "off" not in text and "default" not in text:
                problems.append(f"{command} {name}: a switch whose help does not say it is off by default")
    assert not problems, "\n".join(problems)


def test_the_help_shows_the_default():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    text = sub.choices["simulate"].format_help()
    assert "(default: bmr)" in re.sub(r"\s+", " ", text)  # added by the parser where the help does not say


def test_the_readme_synopsis_lists_every_option():
    readme = README.read_text(encoding="utf-8")
    section = readme.split("## Command line", 1)[1].split("\n## ", 1)[0]
    synopsis = section.split("```sh", 1)[1].split("```", 1)[0]
    missing = []
    for command, parser in _commands(build_parser()):
        lines = [line for line in synopsis.splitlines() if re.match(rf"\s*hydrogas {re.escape(command)}\b", line)]
        if not lines:
            missing.append(f"{command}: no synopsis line")
            continue
        # A command's synopsis runs on over continuation lines ('\\') and the shared option groups' notes.
        start = synopsis.splitlines().index(lines[0])
        block = []
        for line in synopsis.splitlines()[start:]:
            block.append(line)
            if not line.rstrip().endswith("\\"):
                break
        text = "\n".join(block) + "\n" + "\n".join(line for line in synopsis.splitlines() if line.lstrip().startswith("#"))
        for action in parser._actions:
            for option in action.option_strings:
                if option in ("-h", "--help"):
                    continue
                if not re.search(rf"{re.escape(option)}(?![\w-])", text):
                    missing.append(f"{command}: {option}")
    assert not missing, "README synopsis misses: " + ", ".join(missing)
