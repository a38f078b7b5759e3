"""Parsing the command line: one-line usage errors, no abbreviations, negative numbers
as values, and the ranged types of the numeric options.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import math
import os
import re
import stat
import sys

from ..conditioning import ConditionLimits
from ..errors import Upu3Error, show
from ..io.output import STDOUT, write_stdout
from ..userfiles import empty_name, file_identity

DEFAULT_SAMPLES = 31


STRICT_FAILURE = 1  # exit status of `check --strict` when the platform has a free motion


class UsageError(Upu3Error):
    """A command-line option is malformed."""


def _print(message: str, file=None) -> None:
    """``--help`` and ``--version`` text: through :func:`write_stdout`, so that a full or
    closed stdout fails with one line and status 2 (argparse would drop the error, and
    exit 0 with the text lost); to another stream (stderr) as it can."""
    if not message:
        return
    if file is None or file is sys.stdout:
        write_stdout(message)
    else:
        with contextlib.suppress(OSError, ValueError):
            file.write(message)


class VersionAction(argparse.Action):
    """``--version``: the version on standard output (:func:`write_stdout`), then exit 0."""

    def __init__(self, option_strings, version: str, dest=argparse.SUPPRESS, **kwargs) -> None:
        kwargs.setdefault("default", argparse.SUPPRESS)
        kwargs.setdefault("help", "show program's version number and exit")
        super().__init__(option_strings, dest, nargs=0, **kwargs)
        self.version = version

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        _print(f"{self.version}\n")
        parser.exit()


# A value that starts like a negative number (``-0.1,0,0``, ``-1,0``, ``-.5``, ``-2e-3``)
# is a value, never an option: argparse's own test accepts only a single plain number.
_NEGATIVE_NUMBER = re.compile(r"^-\.?\d")


_INVALID_CHOICE = re.compile(r"invalid choice: '(.*)' \(choose from (.*)\)$")


def _nearest_choice(message: str) -> str:
    """``; did you mean 'solve'?`` after argparse's ``invalid choice: 'solv' (choose from
    ...)`` (a command, a paper case, a format), when one choice is close."""
    match = _INVALID_CHOICE.search(message)
    if not match:
        return ""
    choices = re.findall(r"'([^']*)'", match.group(2))
    close = difflib.get_close_matches(match.group(1), choices, n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, raised rather than printed.

    Options are never abbreviated (``--dur`` is refused, not taken for ``--duration``);
    an unknown option is answered with the nearest known option of its command.
    """

    def __init__(self, *args, **kwargs) -> None:
        kwargs["allow_abbrev"] = False
        # Every action of this parser, as added (--help and the mutually exclusive groups'
        # included): what it knows, for the hint to an unknown option, the values that look
        # like negative numbers, and the required options.
        self.known_actions: list[argparse.Action] = []
        super().__init__(*args, **kwargs)

    def add_argument(self, *args, **kwargs) -> argparse.Action:
        action = super().add_argument(*args, **kwargs)
        self.known_actions.append(action)
        return action

    def add_mutually_exclusive_group(self, **kwargs):
        group = super().add_mutually_exclusive_group(**kwargs)
        add = group.add_argument

        def add_argument(*args, **kwargs) -> argparse.Action:
            action = add(*args, **kwargs)
            self.known_actions.append(action)
            return action

        group.add_argument = add_argument  # type: ignore[method-assign]
        return group

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}{_nearest_choice(message)}")

    def print_help(self, file=None) -> None:
        _print(self.format_help(), file)

    def print_usage(self, file=None) -> None:
        _print(self.format_usage(), file)

    def exit(self, status: int = 0, message: str | None = None):  # type: ignore[override]
        if message:
            _print(message, sys.stderr)
        super().exit(status)

    def _option_values(self, args: list[str]) -> list[str]:
        """``args`` with each value that starts like a negative number (``-0.1,0,0``)
        joined to the option before it that takes one (``--amplitude=-0.1,0,0``): a
        value, never an option, however argparse reads a leading ``-``."""
        takes_value = {
            option
            for action in self.known_actions
            if action.nargs is None  # one value (store_true and the like take none)
            for option in action.option_strings
        }
        # A positional (a file name such as -1.toml) that starts so: after a "--" at the
        # end, in order (the command of the top parser is not moved).
        positional = any(
            not action.option_strings and action.nargs != argparse.PARSER
            for action in self.known_actions
        )
        joined: list[str] = []
        moved: list[str] = []
        words = iter(args)
        for word in words:
            if word == "--":
                joined += [word, *words]
                break
            if positional and _NEGATIVE_NUMBER.match(word):
                moved.append(word)
                continue
            if word in takes_value:
                value = next(words, None)
                if value is not None and _NEGATIVE_NUMBER.match(value):
                    joined.append(f"{word}={value}")
                    continue
                joined.append(word)
                if value is not None:
                    joined.append(value)
                continue
            joined.append(word)
        if moved:
            joined += moved if "--" in joined else ["--", *moved]
        return joined

    def parse_known_args(self, args=None, namespace=None):  # type: ignore[override]
        args = self._option_values(list(sys.argv[1:] if args is None else args))
        try:
            namespace, extras = super().parse_known_args(args, namespace)
        except UsageError as missing:
            if not str(missing).startswith(f"{self.prog}: the following arguments are required"):
                raise
            # A mistyped required option (--force for --forces): name the typo, not the gap.
            extras = self._extras_ignoring_required(args, missing)
            if extras:
                self.error(self._unrecognized(extras[0]))
            raise
        if extras:
            self.error(self._unrecognized(extras[0]))
        return namespace, extras

    def _extras_ignoring_required(self, args, missing: UsageError) -> list[str]:
        required = [action for action in self.known_actions if action.required]
        try:
            for action in required:
                action.required = False
            _, extras = super().parse_known_args(args, None)
        except UsageError:
            raise missing from None
        finally:
            for action in required:
                action.required = True
        return extras

    def _unrecognized(self, argument: str) -> str:
        """``unrecognized argument X``, with the nearest option of this command."""
        if not argument.startswith("-") or _NEGATIVE_NUMBER.match(argument):
            return f"unrecognized argument {plain_option(argument)}"
        name = argument.split("=", 1)[0]
        known = sorted(
            option
            for action in self.known_actions
            for option in action.option_strings
            if option.startswith("--") and option not in ("--help", "--version")
        )
        starting = [option for option in known if option.startswith(name)]
        close = starting or difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        if len(close) == 1:
            hint = f"; did you mean {close[0]}?"
        elif close:
            hint = f"; did you mean one of {', '.join(close)}?"
        else:
            hint = f"; {self.prog} knows {', '.join(known)}" if known else ""
        return f"unrecognized argument {plain_option(name)}{hint}"


# The options that name a path (argparse's dest: as the user writes it); each refuses
# an empty name here, in one place, before any work.
PATH_OPTIONS = {
    "config": "--config",
    "out": "--out",
    "output": "-o",
    "forces": "--forces",
    "trajectory": "--trajectory",
    "measurements": "--measurements",
    "validate": "--validate",
}
_EMPTY_HINTS = {"config": " (leave --config out for the paper's manipulator)"}


def check_path_options(args: argparse.Namespace) -> None:
    """Refuse an empty (or blank) path given to any option of :data:`PATH_OPTIONS`:
    ``''`` would otherwise mean the current folder."""
    for dest, option in PATH_OPTIONS.items():
        value = getattr(args, dest, None)
        if value is not None and empty_name(value):
            raise UsageError(f"{option} {value!r}: empty file name{_EMPTY_HINTS.get(dest, '')}")


# The options that name an input file (argparse's dest: as the user writes it), and
# those that name an output file: no output may be one of the inputs.
INPUT_OPTIONS = {
    "config": "--config",
    "trajectory": "--trajectory",
    "forces": "--forces",
    "spec": "SPEC.toml",
    "measurements": "--measurements",
    "validate": "--validate",
}
OUTPUT_OPTIONS = {"output": "-o"}


def _path_word(value: object) -> str:
    """A path for a message: as typed when plain (however long), else quoted."""
    text = str(value)
    return text if text and text.isprintable() and " " not in text else repr(text)


def check_outputs_are_not_inputs(args: argparse.Namespace) -> None:
    """Refuse, before any work, an output file (``-o``, or standard output redirected
    into a file) that is one of the input files (the same file by
    :func:`os.path.samefile`: a symbolic link to it, a hard link), naming both options.

    Files named inside the inputs (a trajectory's table, a sweep's model) and the files
    of an output folder are refused where they are written (:func:`upu3.io.output.open_output`,
    :func:`upu3.io.transaction.write_folder`), before anything is replaced.
    """
    inputs = []
    for dest, option in INPUT_OPTIONS.items():
        value = getattr(args, dest, None)
        identity = None if value is None else file_identity(value)
        if identity is not None:
            inputs.append((identity, f"{option} {_path_word(value)}"))
    if not inputs:
        return
    outputs = []
    for dest, option in OUTPUT_OPTIONS.items():
        value = getattr(args, dest, None)
        if value is not None and value != STDOUT:
            outputs.append((file_identity(value), f"{option} {_path_word(value)}"))
    try:  # standard output redirected into a file (`> cfg.toml`, `>> cfg.toml`)
        status = os.fstat(sys.stdout.fileno())
        if stat.S_ISREG(status.st_mode):
            outputs.append(((status.st_dev, status.st_ino), "standard output"))
    except (OSError, ValueError, AttributeError):  # closed, or not a descriptor (a test)
        pass
    for identity, output in outputs:
        for same, where in inputs:
            if identity is not None and identity == same:
                raise UsageError(f"{output} is the same file as {where}")


def plain_option(text: str) -> str:
    """A command-line word for a one-line message: as typed when plain, else quoted."""
    return text if text.isprintable() and " " not in text and len(text) <= 40 else show(text, 40)


def parse_numbers(option: str, text: str, count: int | None = None) -> list[float]:
    values = []
    for item in text.split(","):
        item = item.strip()
        try:
            value = float(item)
        except ValueError:
            raise UsageError(f"{option} {text!r}: {item!r} is not a number") from None
        if not math.isfinite(value):
            raise UsageError(f"{option} {text!r}: {item!r} is not a finite number")
        values.append(value)
    if count is not None and len(values) != count:
        raise UsageError(f"{option} {text!r}: expected {count} comma-separated numbers")
    return values


def column_names(
    text: str, option: str = "--columns", known: str = "as in the CSV header"
) -> list[str]:
    """The names of ``NAME,NAME,...`` (spaces around a name ignored), none empty; an empty
    one is refused saying where the names come from (``known``)."""
    names = [item.strip() for item in text.split(",")]
    if "" in names:
        raise UsageError(f"{option} {plain_option(text)}: an empty name; give NAME,... {known}")
    return names


MAX_SAMPLES = 1_000_000


MAX_RANDOM = 10_000


def ranged(convert: type, low: float, high: float, below: str, above: str):
    """An argparse type: ``convert(text)`` (int or float), finite, within [low, high];
    ``below`` and ``above`` say the rule a value out of range broke."""
    noun = "an integer" if convert is int else "a number"

    def parse(text: str):
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {noun}") from None
        if not (math.isfinite(value) and value >= low):
            raise argparse.ArgumentTypeError(f"{text!r} must be {below}")
        if value > high:
            raise argparse.ArgumentTypeError(f"{text!r} must be {above}")
        return value

    return parse


positive_float = ranged(
    float, math.ulp(0.0), math.inf, "a finite number > 0", "a finite number > 0"
)


sample_count = ranged(int, 2, MAX_SAMPLES, ">= 2 (both ends are included)", f"<= {MAX_SAMPLES}")


condition_limit_type = ranged(
    float,
    1.0,
    ConditionLimits().error,
    f"between 1 and {ConditionLimits().error:g}",
    f"between 1 and {ConditionLimits().error:g}",
)


non_negative_int = ranged(int, 0, MAX_RANDOM, ">= 0", f"<= {MAX_RANDOM}")


def one_line(message: object) -> str:
    """Any message on one line (a last guard: messages are written as one line already)."""
    return " ".join(str(message).split())


def say(line: str) -> None:
    """One line on stderr, only there: dropped when stderr is closed or broken (the exit
    status still tells)."""
    stream = sys.stderr
    if stream is None:
        return
    with contextlib.suppress(OSError, ValueError):
        stream.write(line + "\n")
        stream.flush()


_SAID: set[tuple[str, str, int]] = set()


def one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Print a warning in one line; a near-singular pose's with the pose (its ``detail``),
    once per sentence and call site, as Python's default filter did when the message held
    the pose (the command line lets every NearSingularWarning through to here)."""
    detail = getattr(message, "detail", None)
    if detail is not None:
        key = (detail, str(filename), int(lineno))
        if key in _SAID:
            return
        _SAID.add(key)
        message = detail
    say(f"upu3: warning: {one_line(message)}")
