"""Plain prompts: a question, the keys it takes, a line of input (no terminal UI library).

Keys: Enter (the default), ``r`` retake, ``k`` keep, ``c`` calibrate, ``q``
quit. In ``--yes`` mode every question takes its default (what the session
advises) without reading anything, for scripted sessions.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from typing import TextIO


class Prompter:
    """Asks the operator.

    Args:
        out: where questions and messages go.
        source: where answers come from (a line each); None: stdin.
        assume_default: answer every question with its default (``--yes``).
    """

    def __init__(self, out: TextIO | None = None, source: TextIO | None = None, *,
                 assume_default: bool = False) -> None:
        self.out = out or sys.stdout
        self.source = source or sys.stdin
        self.assume_default = assume_default

    def say(self, text: str) -> None:
        """One line to the operator."""
        self.out.write(text + "\n")
        self.out.flush()

    def ask(self, question: str, keys: Mapping[str, str], default: str) -> str:
        """Ask until a known key (or Enter) is answered.

        Args:
            question: what is asked.
            keys: key -> what it does (``{"r": "retake", "k": "keep"}``); the
                empty string is Enter.
            default: the key Enter (and ``--yes``) stands for.

        Returns:
            The key; ``q`` at the end of the input (the operator's input is gone).
        """
        shown = ", ".join(f"{'Enter' if k == '' else k} {what}" for k, what in keys.items())
        prompt = f"{question} [{shown}] "
        while True:
            self.out.write(prompt)
            if self.assume_default:
                self.out.write(f"{default or 'Enter'} (--yes)\n")
                self.out.flush()
                return default
            self.out.flush()
            line = self.source.readline()
            if not line:
                self.out.write("\n")
                return "q"
            key = line.strip().lower()
            if key == "":
                return default
            if key in keys:
                return key
            self.say(f"unknown key {key!r}")
