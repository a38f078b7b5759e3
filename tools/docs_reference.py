"""The generated parts of the documentation site (an MkDocs hook, run by ``mkdocs build``).

A page holds a marker, ``<!-- upu3:NAME -->``, on a line of its own; the hook replaces it
with Markdown made from the code itself, so that no reference is written by hand:

* ``api``: every public name of :mod:`upu3` (its ``__all__``), grouped by the subpackage
  that defines it, each as a mkdocstrings block (its docstring, signature, shapes, units);
* ``cli``: every command of ``upu3`` and every option, from the argparse parsers
  (:func:`upu3.app.cli.build_parser`), with its value, default and help;
* ``manipulator-file``: every key of the manipulator file, from its declaration
  (:func:`upu3.model.config.key_reference`);
* ``performance``: one table per machine, from the data files ``make bench`` writes
  (``docs/performance/<machine>.json``);
* ``changelog``: the repository's ``CHANGELOG.md``.

Every function that makes Markdown works without MkDocs, so the tests call them directly
(tests/docs/test_docs_reference.py). Nothing here reaches the network.
"""

from __future__ import annotations

import argparse
import html
import importlib
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARKER = re.compile(r"^<!-- upu3:([a-z-]+) -->$", re.M)

# The subpackages' sections of the API page, in the order a reader meets them; a name
# defined elsewhere gets a section named by its module.
API_SECTIONS = {
    "model": "The manipulator and its model",
    "motion": "Motions",
    "kinematics": "Kinematics",
    "dynamics": "Inverse dynamics and sizing",
    "analysis": "Analyses: mobility, workspace, fitting",
    "simulation": "Forward dynamics",
    "conditioning": "Singularity limits",
    "errors": "Errors and warnings",
    "upu3": "Design sweeps and the version",
}


def _source_on_path() -> None:
    """The worktree's own ``src`` first on the path, so the site documents this code."""
    source = str(ROOT / "src")
    if source not in sys.path:
        sys.path.insert(0, source)


# ------------------------------------------------------------------------- the API
def _home(name: str, value: object) -> str:
    """The subpackage of upu3 that defines the public ``name`` (``model``, ...)."""
    import upu3

    module = getattr(value, "__module__", None)
    if isinstance(module, str) and module.startswith("upu3."):
        return module.split(".")[1].lstrip("_") or "upu3"
    for sub in API_SECTIONS:
        package = getattr(upu3, sub, None)
        if package is not None and getattr(package, name, None) is value:
            return sub
    return "upu3"


def api_names() -> dict[str, list[str]]:
    """Every name of ``upu3.__all__``, by section, in the order of ``__all__``."""
    _source_on_path()
    import upu3

    sections: dict[str, list[str]] = {}
    for name in upu3.__all__:
        home = _home(name, getattr(upu3, name))
        if home == "_version" or name == "__version__":
            home = "upu3"
        sections.setdefault(home, []).append(name)
    order = list(API_SECTIONS)
    return dict(sorted(sections.items(), key=lambda item: (order + [item[0]]).index(item[0])))


def api_markdown() -> str:
    """The API page's body: one section per subpackage, one mkdocstrings block per name."""
    lines = []
    for section, names in api_names().items():
        title = API_SECTIONS.get(section, f"upu3.{section}")
        lines += [f"## {title}", ""]
        lines += [", ".join(f"[`{name}`](#upu3.{name})" for name in names), ""]
        for name in names:
            lines += [f"::: upu3.{name}", ""]
    return "\n".join(lines)


# Sphinx roles in the docstrings (``:class:`~upu3.model.Manipulator```), as the Markdown
# of mkdocstrings renders them: ``:class:<code>~upu3.model.Manipulator</code>``.
_ROLE = re.compile(r":(?:class|func|meth|attr|data|mod|exc|obj):<code>(~?)([\w.]+)</code>")


def link_roles(page_html: str, public: set[str]) -> str:
    """Each Sphinx role of a rendered docstring as code, named as the role asks (``~``:
    its last part), and a link to its entry when it is a public name of upu3."""

    def replace(match: re.Match[str]) -> str:
        tilde, path = match.groups()
        shown = path.rsplit(".", 1)[-1] if tilde else path
        target = _public_target(path, public)
        code = f"<code>{html.escape(shown)}</code>"
        return f'<a href="#{target}">{code}</a>' if target else code

    return _ROLE.sub(replace, page_html)


def _public_target(path: str, public: set[str]) -> str | None:
    """The anchor (``upu3.Manipulator``) of the public entry that ``path`` names, or None
    (a private name, a method, a module)."""
    import upu3

    head, _, rest = path.partition(".")
    if head != "upu3" or not rest:
        return None
    value: object = upu3
    parts = rest.split(".")
    for k, part in enumerate(parts):
        try:
            value = getattr(value, part)
        except AttributeError:
            try:
                value = importlib.import_module(".".join(["upu3", *parts[: k + 1]]))
            except ImportError:
                return None
    for name in public:
        if getattr(upu3, name) is value and callable(value):
            return f"upu3.{name}"
    return None


# --------------------------------------------------------------------- the command line
def _escape(text: str) -> str:
    """Help text as Markdown: the characters Markdown would read escaped, ``code`` kept."""
    parts = re.split(r"(`[^`]+`)", text)
    for k in range(0, len(parts), 2):
        piece = html.escape(parts[k], quote=False)
        parts[k] = re.sub(r"([\\*_\[\]|])", r"\\\1", piece)
    return "".join(parts).replace("\n", " ")


def _help(action: argparse.Action, prog: str) -> str:
    """An action's help with argparse's ``%(default)s``-style fields filled in, as
    ``--help`` prints it."""
    if not action.help or action.help == argparse.SUPPRESS:
        return ""
    fields = {k: v for k, v in vars(action).items() if v is not argparse.SUPPRESS}
    fields["prog"] = prog
    if fields.get("choices") is not None:
        fields["choices"] = ", ".join(map(str, fields["choices"]))
    return action.help % fields


def _value(action: argparse.Action) -> str:
    """What an option takes: its choices, its metavar, or nothing (a flag)."""
    if action.nargs == 0:
        return ""
    if action.choices is not None:
        return "{" + ",".join(map(str, action.choices)) + "}"
    if action.metavar is not None:
        return str(action.metavar)
    return action.dest.upper()


def _default(action: argparse.Action) -> str:
    if action.required:
        return "required"
    if action.nargs == 0:  # a flag
        return "off"
    if action.default is None or action.default is argparse.SUPPRESS:
        return "—"
    return f"`{action.default}`"


def _subcommands(parser: argparse.ArgumentParser) -> list[tuple[str, str, argparse.ArgumentParser]]:
    """The parser's commands: (name, one-line help, parser)."""
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {choice.dest: choice.help or "" for choice in action._choices_actions}
            for name, sub in action.choices.items():
                found.append((name, helps.get(name, ""), sub))
    return found


def _block(text: str) -> list[str]:
    return ["```text", text.rstrip("\n"), "```", ""]


def _prose(text: str | None, parser: argparse.ArgumentParser) -> list[str]:
    if not text:
        return []
    if issubclass(parser.formatter_class, argparse.RawDescriptionHelpFormatter):
        return _block(text)
    return [_escape(" ".join(text.split())), ""]


def _command(parser: argparse.ArgumentParser, summary: str, level: int) -> list[str]:
    """One command's section: its summary, description, usage, a table of its options and
    arguments, and its epilog."""
    prog = parser.prog
    lines = [f"{'#' * level} `{prog}`", ""]
    if summary:
        lines += [_escape(summary), ""]
    lines += _prose(parser.description, parser)
    lines += _block(parser.format_usage().removeprefix("usage: "))
    rows = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction | argparse._HelpAction):
            continue
        if action.help == argparse.SUPPRESS:
            continue
        names = ", ".join(f"`{name}`" for name in action.option_strings) or f"`{action.dest}`"
        value = _value(action)
        rows.append(
            f"| {names} | {f'`{value}`' if value else ''} | {_default(action)} | "
            f"{_escape(_help(action, prog))} |"
        )
    if rows:
        lines += ["| option | value | default | what it does |", "| --- | --- | --- | --- |"]
        lines += rows + [""]
    for group in parser._mutually_exclusive_groups:
        names = [f"`{a.option_strings[0]}`" for a in group._group_actions if a.option_strings]
        lines += [f"At most one of {', '.join(names)}.", ""]
    lines += _prose(parser.epilog, parser)
    for _, help_text, sub in _subcommands(parser):
        lines += _command(sub, help_text, min(level + 1, 6))
    return lines


def cli_markdown() -> str:
    """The command-line page's body: the ``upu3`` program, then every command, from the
    parsers the program itself uses."""
    _source_on_path()
    from upu3.app.cli import build_parser

    parser = build_parser()
    commands = _subcommands(parser)
    lines = ["| command | what it does |", "| --- | --- |"]
    lines += [f"| [`upu3 {name}`](#upu3-{name}) | {_escape(text)} |" for name, text, _ in commands]
    lines += [""]
    top = _command(parser, "", 2)
    # The program's own options and exit statuses first, then one section per command.
    return "\n".join(lines + top)


# -------------------------------------------------------------------- the manipulator file
def _cell(text: str) -> str:
    return _escape(text) if text else ""


def manipulator_file_markdown() -> str:
    """The file reference's body: one table per section, a row per key."""
    _source_on_path()
    import upu3
    from upu3.model.config import key_reference

    lines: list[str] = []
    section = None
    for row in key_reference(upu3.Manipulator()):
        if row["section"] != section:
            section = row["section"]
            lines += ["", f"## `[{section}]`", ""]
            lines += ["| key | type | unit | bounds | default | meaning |"]
            lines += ["| --- | --- | --- | --- | --- | --- |"]
        lines.append(
            f"| `{row['key']}` | {_cell(row['type'])} | {_cell(row['unit'])} | "
            f"{_cell(row['bounds'])} | {_cell(row['default'])} | {_cell(row['doc'])} |"
        )
    return "\n".join(lines[1:]) + "\n"


# -------------------------------------------------------------------------- performance
def _number(value: float | None, digits: int = 0) -> str:
    if value is None:
        return "—"
    return f"{value:,.{digits}f}".replace(",", " ")


def performance_markdown(folder: Path | None = None) -> str:
    """One section per machine (a data file of ``make bench``), newest first: the machine,
    the versions, the date and load, then its figures."""
    folder = folder or ROOT / "docs" / "performance"
    records = [json.loads(path.read_text()) for path in sorted(folder.glob("*.json"))]
    if not records:
        raise ValueError(f"no benchmark data in {folder} (make bench writes it)")
    records.sort(key=lambda record: record["date"], reverse=True)
    lines = []
    for record in records:
        lines += _machine_section(record)
    return "\n".join(lines)


def _machine_section(record: dict) -> list[str]:
    machine, versions = record["machine"], record["versions"]
    load = record["load_average"]
    lines = [f"## {machine['cpu']}, {machine['cores']} cores", ""]
    lines += [
        f"Measured {record['date']}; "
        + ", ".join(f"{name} {version}" for name, version in versions.items())
        + f"; load average {load['start']:.1f} at the start, {load['end']:.1f} at the end "
        f"({machine['cores']} cores).",
        "",
        "| method | output | samples | threads | wall [s] | samples/s | CPU [s] "
        "| CPU samples/s | peak [MB] | serial share |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for row in record["batch"]:
        share, process = row["serial_share"], row.get("process_cpu_s")  # files of before: none
        peak = _number(row["peak_mb"]) if row["peak_mb"] else "—"  # forces alone: not measured
        lines.append(
            f"| {row['method']} | {row['output']} | {_number(row['samples'])} | "
            f"{row['threads']} | {row['wall_s']:.3f} | {_number(row['samples_per_s'])} | "
            f"{'—' if process is None else f'{process:.3f}'} | "
            f"{_number(row['cpu_samples_per_s'])} | {peak} | "
            f"{'—' if share is None else f'{share:.4f}'} |"
        )
    loop = record.get("block_loop")
    if loop:  # the recursive block loop's assembly (files of before have none)
        arithmetic = loop["packed"] + loop["scalar"]
        lines += [
            "",
            f"The recursive block loop ({loop['block']} samples a block), vectorized: "
            f"{loop['packed']} of its {arithmetic} arithmetic instructions packed "
            f"({loop['packed'] / max(arithmetic, 1):.0%}; {loop['ymm']} on ymm, {loop['zmm']} "
            f"on zmm registers); LLVM's scalar copy of the loop, run only if its arrays "
            f"overlapped, holds {loop['scalar_elsewhere']} scalar ones.",
        ]
    lines += [
        "",
        "| method | `Solver.forces` [µs] | `inverse_dynamics`, N = 1 [µs] "
        "| the same through the pieces [µs] | flops/sample | of which trig/sqrt/div |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for row in record["single_call"]:
        pieces = row.get("inverse_dynamics_n1_pieces_us")  # files of before: not measured
        lines.append(
            f"| {row['method']} | {row['solver_forces_us']:.2f} | "
            f"{row['inverse_dynamics_n1_us']:.2f} | "
            f"{'—' if pieces is None else f'{pieces:.2f}'} | {row['flops_per_sample']} | "
            f"{row['trig_sqrt_div_per_sample']} |"
        )
    lines += ["", "| ratio or time | value |", "| --- | ---: |"]
    for name, value in record["ratios"].items():
        lines.append(f"| {_escape(name)} | {value:.2f} |")
    peer = record.get("pinocchio_peer_us_per_sample")
    if peer is not None:
        lines.append(f"| Pinocchio peer (RNEA + loop constraints), µs per sample | {peer:.1f} |")
    fresh = record["fresh_process"]
    lines.append(f"| fresh process: `import upu3` [s] | {fresh['import_s']:.3f} |")
    if "import_numpy_s" in fresh:  # the peer, in the same run (files of before it lack it)
        lines.append(f"| fresh process: `import numpy` [s] | {fresh['import_numpy_s']:.3f} |")
    lines.append(
        f"| fresh process: import + first result, kernel cached [s] | "
        f"{fresh['first_result_s']:.2f} |"
    )
    lines.append("")
    operations = record["operations"]
    lines += ["Operations per sample, counted in the kernel:", ""]
    for name, counts in operations.items():
        detail = ", ".join(f"{k} {v}" for k, v in counts.items() if k != "total")
        lines.append(f"- {name}: {counts['total']} ({detail})")
    arguments = record["arguments"]
    lines += [
        "",
        f"Run: `python benchmarks/bench_kernel.py --size {arguments['size']} "
        f"--reactions-size {arguments['reactions_size']} --repeat {arguments['repeat']}`.",
        "",
    ]
    return lines


# --------------------------------------------------------------------------- changelog
def changelog_markdown() -> str:
    """The repository's CHANGELOG.md, below the page's own title."""
    text = (ROOT / "CHANGELOG.md").read_text()
    return text.split("\n", 1)[1] if text.startswith("# ") else text


GENERATORS = {
    "api": api_markdown,
    "cli": cli_markdown,
    "manipulator-file": manipulator_file_markdown,
    "performance": performance_markdown,
    "changelog": changelog_markdown,
}


def expand(markdown: str) -> str:
    """``markdown`` with every marker replaced by what it names (an unknown one fails)."""

    def replace(match: re.Match[str]) -> str:
        name = match.group(1)
        if name not in GENERATORS:
            raise ValueError(f"unknown marker <!-- upu3:{name} -->; known: {', '.join(GENERATORS)}")
        return GENERATORS[name]()

    return MARKER.sub(replace, markdown)


# ------------------------------------------------------------------------ MkDocs events
def on_config(config, **kwargs):
    _source_on_path()
    return config


def on_page_markdown(markdown, page, config, files, **kwargs):
    return expand(markdown)


def on_page_content(page_html, page, config, files, **kwargs):
    if "doc doc-object" not in page_html:  # only pages with mkdocstrings blocks
        return page_html
    import upu3

    return link_roles(page_html, set(upu3.__all__))
