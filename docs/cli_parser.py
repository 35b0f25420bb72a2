"""The command-line parser as the reference page shows it: `cli.build_parser`
with the help texts escaped for reStructuredText (sphinx-argparse reads them
as RST, where a formula such as |psi| would be a substitution)."""
import argparse

from wheelshimmy.cli import build_parser


def _escape(text):
    return text.replace("|", r"\|") if isinstance(text, str) else text


def parser() -> argparse.ArgumentParser:
    """`wheelshimmy.cli.build_parser` with every help, description and epilog escaped."""
    top = build_parser()
    pending = [top]
    while pending:
        current = pending.pop()
        current.description, current.epilog = _escape(current.description), _escape(current.epilog)
        for action in current._actions:
            action.help = _escape(action.help)
            if isinstance(action, argparse._SubParsersAction):
                pending += list(action.choices.values())
                for choice in action._choices_actions:
                    choice.help = _escape(choice.help)
    return top
