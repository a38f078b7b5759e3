"""The documentation's generated reference (tools/docs_reference.py) says what the code
does: every command and option ``--help`` lists, every key of the manipulator file with
the bounds the reader enforces and the defaults it takes, every public name."""

from __future__ import annotations

import importlib.util
import json
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from conftest import run

import upu3
from upu3.errors import ConfigError
from upu3.model.config import key_reference, parse_mapping
from upu3.model.declaration import DECLARATION, KIND_TYPES, SECTIONS
from upu3.model.structure import Structure

ROOT = Path(__file__).resolve().parents[2]


def _hook():
    spec = importlib.util.spec_from_file_location(
        "docs_reference", ROOT / "tools" / "docs_reference.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def hook():
    return _hook()


# ------------------------------------------------------------------ the command line
def _help_text(capsys, *command: str) -> str:
    """What ``upu3 COMMAND --help`` prints (argparse ends it with SystemExit(0))."""
    with pytest.raises(SystemExit) as done:
        run(capsys, *command, "--help")
    assert done.value.code in (0, None)
    return capsys.readouterr().out


def _block(text: str, title: str) -> list[str]:
    """The lines of one block of ``--help`` (``options:``, ``positional arguments:``)."""
    lines, inside = [], False
    for line in text.splitlines():
        if line == title:
            inside = True
        elif inside and line and not line.startswith(" "):
            break
        elif inside:
            lines.append(line)
    return lines


def _commands(text: str) -> list[str]:
    """The subcommands a ``--help`` lists (4-space indented names under the metavar)."""
    return re.findall(
        r"^    ([a-z]+)(?:\s|$)", "\n".join(_block(text, "positional arguments:")), re.M
    )


def _options(text: str) -> list[str]:
    """Every option string of the ``options:`` block, ``-h/--help`` aside."""
    found = []
    for line in _block(text, "options:"):
        if line.startswith("  -"):
            first_column = re.split(r"\s{2,}", line.strip())[0]
            found += re.findall(r"(?<![\w-])(--?[A-Za-z][\w-]*)", first_column)
    return [name for name in found if name not in ("-h", "--help")]


def _section(markdown: str, prog: str) -> str:
    """The part of the generated page about ``prog`` (to the next command's heading)."""
    match = re.search(rf"^#+ `{re.escape(prog)}`\n(.*?)(?=^#+ `|\Z)", markdown, re.M | re.S)
    assert match, f"the command-line reference has no section for {prog}"
    return match.group(1)


def test_cli_reference_has_every_option_of_every_command(capsys, hook):
    """Walking ``upu3 --help`` and each command's ``--help`` (what a user reads, not the
    parser the generator walks): every command has its section, and every option its row
    in it; a missing one fails."""
    markdown = hook.cli_markdown()
    top = _help_text(capsys)
    queue = [("upu3", [], top)]
    seen = 0
    while queue:
        prog, words, text = queue.pop()
        section = _section(markdown, prog)
        for option in _options(text):
            row = rf"^\| (`[\w-]+`, )*`{re.escape(option)}`(, `[\w-]+`)* \|"
            assert re.search(row, section, re.M), f"{prog} {option} has no row in the reference"
            seen += 1
        for command in _commands(text):
            sub_words = [*words, command]
            queue.append((f"{prog} {command}", sub_words, _help_text(capsys, *sub_words)))
    assert seen > 100  # every command's options were read, not an empty walk
    assert "`upu3 export mjcf`" in markdown and "`SPEC.toml`" in markdown


def test_cli_reference_gives_each_default(hook):
    """Each option with a default has it in its row; a flag says off; a required one says so."""
    import argparse

    from upu3.app.cli import build_parser

    markdown = hook.cli_markdown()
    rows = {}
    for line in markdown.splitlines():
        if line.startswith("| `-"):
            rows.setdefault(line.split(" | ")[0], []).append(line)
    solve = _section(markdown, "upu3 solve")
    assert re.search(r"^\| `--method` \| `\{recursive,lagrange\}` \| `recursive` \|", solve, re.M)
    assert re.search(r"^\| `--condition-limit` \| `C` \| `1000.0` \| .*default 1000;", solve, re.M)
    assert re.search(r"^\| `-o`, `--output` \| `FILE` \| `-` \|", solve, re.M)
    assert re.search(r"^\| `--allow-limits` \| +\| off \|", solve, re.M)
    fk = _section(markdown, "upu3 fk")
    assert re.search(r"^\| `--sliders` \| `LA,LB,LC` \| required \|", fk, re.M)
    parser = build_parser()
    for name, _, sub in hook._subcommands(parser):
        section = _section(markdown, f"upu3 {name}")
        for action in sub._actions:
            if action.option_strings and action.default not in (None, False, argparse.SUPPRESS):
                row = next(
                    line
                    for line in section.splitlines()
                    if line.startswith(f"| `{action.option_strings[0]}`")
                )
                assert f"`{action.default}`" in row, (name, action.option_strings, row)


# ------------------------------------------------------------- the manipulator file
def test_every_key_of_the_file_has_a_unit_and_a_doc():
    """Each declared key has a one-line doc, and a unit unless its value is a word."""
    for key in DECLARATION:
        assert key.doc and "\n" not in key.doc, key.dotted
        assert bool(key.unit) == (key.kind not in ("reference", "axes")), (key.dotted, key.unit)
        assert key.kind in KIND_TYPES and key.bounds, key.dotted


# A value of each kind the reader accepts (for the paper's manipulator).
_VALID = {
    "length": 0.5,
    "mass": 1.0,
    "angle": 10.0,
    "gravity": 9.81,
    "com": 0.2,
    "inertia": [0.01, 0.3, 0.3],
    "reference": "joint",
    "axes": "vertical",
    "range": [0.1, 0.4],
    "stiffness": 2.0e6,
    "radius": 0.02,
    "margin": 0.005,
    "modulus": 2.1e11,
    "friction": [1.0, 2.0, 3.0],
    "force": [60.0, 60.0, 70.0],
}


def _declared() -> dict[str, set[str]]:
    return {section: set(keys) for section, keys in SECTIONS.items()}


def test_the_reader_accepts_exactly_the_declared_keys():
    """Every name a user might write (every declared key's name, every keyword of the
    manipulator and of its limits), tried in every section and outside any: the reader
    takes exactly the declared keys, and refuses each other one as unknown. A key the
    reader handles but the declaration lacks, or the reverse, fails; and the declared
    keys give every keyword of the manipulator and of its limits, once."""
    import dataclasses

    names = {key.name for key in DECLARATION} | {key.attribute for key in DECLARATION}
    names |= {field.name for field in dataclasses.fields(upu3.Manipulator)}
    names |= {field.name for field in dataclasses.fields(upu3.Limits)}
    names |= {field.name for field in dataclasses.fields(Structure)}
    accepted: dict[str, set[str]] = {}
    for section in [*SECTIONS, "trajectory", "sizing"]:
        for name in sorted(names):
            declared = SECTIONS.get(section, {}).get(name)
            value = _VALID[declared.kind] if declared else 1.0
            try:
                parse_mapping({section: {name: value}})
            except ConfigError as error:
                assert "unknown" in str(error), (section, name, str(error))
            else:
                if section != "trajectory":  # a section read elsewhere, not checked here
                    accepted.setdefault(section, set()).add(name)
    assert accepted == _declared()
    for name in sorted(names - set(SECTIONS)):  # no key is read outside its section
        with pytest.raises(ConfigError, match="is not in a section"):
            parse_mapping({name: 1.0})
    given = [key.attribute for key in DECLARATION if key.attribute != "reference"]
    keywords = [field.name for field in dataclasses.fields(upu3.Manipulator)]
    limits = [field.name for field in dataclasses.fields(upu3.Limits)]
    structure = [field.name for field in dataclasses.fields(Structure)]
    own = [name for name in keywords if name not in ("limits", "structure")]
    assert sorted(given) == sorted(own + limits + structure)


def _written_keys(text: str) -> dict[str, set[str]]:
    """The keys a written file has per section, commented-out ones (derived or absent
    defaults) included."""
    found: dict[str, set[str]] = {}
    section = None
    for line in text.splitlines():
        heading = re.match(r"^\[(\w+)\]", line)
        if heading:
            section = heading.group(1)
            found[section] = set()
        key = re.match(r"^(?:# )?(\w+) = ", line)
        if key and section:
            found[section].add(key.group(1))
    return found


def test_the_written_file_and_the_reference_list_exactly_the_declared_keys(hook, tmp_path):
    """``upu3 config`` (the paper's file, every derived or absent key commented out, and a
    file that gives every key) and the generated reference hold each declared key, once,
    in its section, and no other."""
    every = upu3.Manipulator(
        cylinder_com=0.5,
        piston_com=0.3,
        platform_inertia=(0.05, 0.05, 0.1),
        limits={
            "stroke": [0.0, 1.0], "phi10_deg": [-30, 30], "phi21_deg": [-30, 30],
            "force": [60.0, 60.0, 70.0],
        },
        structure={
            "actuator_stiffness": (2e6, 2e6, 3e6), "cylinder_radius": 0.03,
            "piston_radius": 0.015, "collision_margin": 0.005, "rod_diameter": 0.02,
            "youngs_modulus": 7e10,
        },
    )  # fmt: skip
    written = every.to_toml()
    parsed = tomllib.loads(written)
    assert {section: set(keys) for section, keys in parsed.items()} == _declared()
    assert _written_keys(written) == _declared()
    assert not re.search(r"(?m)^# \w+ = ", written)  # nothing derived or absent: all given
    assert upu3.Manipulator.from_mapping(parsed) == every
    paper = upu3.Manipulator().to_toml()
    structural = ("stiffness", "collision", "structure")  # analyses not asked: not written
    plain = {name: keys for name, keys in _declared().items() if name not in structural}
    assert _written_keys(paper) == plain
    markdown = hook.manipulator_file_markdown()
    listed: dict[str, set[str]] = {}
    for block in markdown.split("## `[")[1:]:
        section = block.split("]`", 1)[0]
        listed[section] = set(re.findall(r"(?m)^\| `(\w+)` \|", block))
    assert listed == _declared()


def test_a_changed_declaration_changes_the_reader_the_file_and_the_reference(monkeypatch, hook):
    """The reader, the written file and the reference read the declaration (no copy of
    its bounds, comments or derivations): a limit, a comment and a derivation changed in
    it change all three."""
    import dataclasses

    import upu3.model.declaration as declaration

    key = SECTIONS["environment"]["gravity"]
    changed = dataclasses.replace(key, limit=20.0, comment="changed", bounds="changed bounds")
    monkeypatch.setitem(SECTIONS["environment"], "gravity", changed)
    monkeypatch.setattr(
        declaration,
        "DECLARATION",
        tuple(changed if entry is key else entry for entry in DECLARATION),
    )
    monkeypatch.setattr(upu3.model.config, "DECLARATION", declaration.DECLARATION)
    with pytest.raises(ConfigError, match=r"environment\.gravity = 25\.0: must be at most 20"):
        parse_mapping({"environment": {"gravity": 25.0}})
    assert "gravity = 9.81           # changed\n" in upu3.Manipulator().to_toml()
    assert "| changed bounds |" in hook.manipulator_file_markdown()


def test_the_file_reference_lists_every_key_with_its_unit(hook):
    markdown = hook.manipulator_file_markdown()
    for row in key_reference(upu3.Manipulator()):
        section = markdown.split(f"## `[{row['section']}]`", 1)[1].split("\n## ", 1)[0]
        line = next(x for x in section.splitlines() if x.startswith(f"| `{row['key']}` |"))
        assert f"| {hook._escape(row['unit'])} |" in line, line


def _literal(default: str) -> str | None:
    """The TOML value a default cell gives: the number itself, or the one after ``here``
    of a derived default; None when the key is absent by default."""
    if default.startswith("absent"):
        return None
    here = re.search(r"\(here (.*)\)$", default)
    return here.group(1) if here else default


def test_the_file_reference_defaults_are_the_defaults():
    """A file that gives every key the default the reference states is the default
    manipulator (the paper's), every derived value included."""
    text = ""
    for section in SECTIONS:
        text += f"[{section}]\n"
        for row in key_reference(upu3.Manipulator()):
            value = _literal(row["default"])
            if row["section"] == section and value is not None:
                text += f"{row['key']} = {value}\n"
    given = upu3.Manipulator.from_mapping(tomllib.loads(text))
    default = upu3.Manipulator()
    written = given.to_dict()  # the file's sections
    for section, table in default.to_dict().items():
        for name, value in table.items():
            got = written[section][name]
            if isinstance(value, str):
                assert got == value, name
            elif section != "limits":  # the numbers to the 12 digits the page shows
                np.testing.assert_allclose(
                    np.array(got, float), np.array(value, float), rtol=1e-12, err_msg=name
                )
    assert given.limits == default.limits


def test_the_file_reference_bounds_are_the_readers():
    """Each number's stated bound is where the reader stops: the bound itself is read,
    just beyond it is refused with the key named (a bound changed in the checks but not
    in the reference, or the reverse, fails)."""
    for row in key_reference(upu3.Manipulator()):
        if row["type"] != "number" or row["bounds"].startswith("0 to"):
            continue
        bound = float(re.search(r"at most (\S+)", row["bounds"]).group(1))
        lowest = -bound if "magnitude" in row["bounds"] else None
        where = f"{row['section']}.{row['key']}"
        for value in (bound, lowest):
            if value is not None:
                parse_mapping({row["section"]: {row["key"]: value}})
        for value in (bound * 1.001, None if lowest is None else lowest * 1.001):
            if value is not None:
                with pytest.raises(ConfigError, match=re.escape(where)):
                    parse_mapping({row["section"]: {row["key"]: value}})
        if row["bounds"].startswith("> 0"):
            with pytest.raises(ConfigError, match=re.escape(where) + r".*must be > 0"):
                parse_mapping({row["section"]: {row["key"]: 0.0}})
        if row["bounds"].startswith(">= 0"):
            parse_mapping({row["section"]: {row["key"]: 0.0}})
            with pytest.raises(ConfigError, match=re.escape(where) + r".*must be >= 0"):
                parse_mapping({row["section"]: {row["key"]: -1e-3}})


# -------------------------------------------------------------------- the API, performance
def test_the_api_page_has_a_block_for_every_public_name(hook):
    markdown = hook.api_markdown()
    blocks = re.findall(r"^::: upu3\.(\S+)$", markdown, re.M)
    assert sorted(blocks) == sorted(upu3.__all__)
    assert hook.api_names()["model"][:2] == ["LEG_NAMES", "Limits"]


def test_the_performance_page_renders_every_data_file(hook, tmp_path):
    """One section per file of docs/performance, with every batch row the bench wrote."""
    committed = sorted((ROOT / "docs" / "performance").glob("*.json"))
    assert committed, "no benchmark data committed (make bench writes docs/performance/)"
    record = json.loads(committed[0].read_text())
    for name in ("cpu", "cores"):
        assert record["machine"][name]
    assert {"python", "numpy", "numba", "upu3"} <= set(record["versions"])
    other = dict(record, date="2000-01-01 00:00 UTC")
    other["machine"] = dict(record["machine"], cpu="Another CPU", slug="another")
    (tmp_path / "a.json").write_text(json.dumps(record))
    (tmp_path / "b.json").write_text(json.dumps(other))
    markdown = hook.performance_markdown(tmp_path)
    assert markdown.index(f"## {record['machine']['cpu']}") < markdown.index("## Another CPU")
    assert markdown.count("| recursive | forces+joints |") == 2 * 2  # 1 and 2 threads
    assert len(
        re.findall(r"^\| (recursive|lagrange) \| (forces|every)", markdown, re.M)
    ) == 2 * len(record["batch"])
    with pytest.raises(ValueError, match="no benchmark data"):
        hook.performance_markdown(tmp_path / "empty")


def test_an_unknown_marker_fails_the_build(hook):
    with pytest.raises(ValueError, match="unknown marker"):
        hook.expand("text\n<!-- upu3:nothing -->\n")


# --------------------------------------------------------------- version and changelog
def test_the_version_is_written_once_and_the_changelog_names_it():
    """pyproject.toml reads the version from upu3/_version.py (no number of its own), and
    the changelog's newest release is that version, in Keep a Changelog's form."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in project["project"]
    assert "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {
        "attr": "upu3._version.__version__"
    }
    changelog = (ROOT / "CHANGELOG.md").read_text()
    releases = re.findall(r"^## \[([^\]]+)\](?: - (\d{4}-\d{2}-\d{2}))?$", changelog, re.M)
    assert releases[0] == ("Unreleased", "")
    assert releases[1][0] == upu3.__version__ and releases[1][1], releases
    for name, _ in releases:
        section = changelog.split(f"## [{name}]", 1)[1].split("\n## ", 1)[0]
        kinds = re.findall(r"^### (\w+)$", section, re.M)
        assert set(kinds) <= {"Added", "Changed", "Deprecated", "Removed", "Fixed", "Security"}


def test_every_option_has_help(hook):
    """An option without help is a row that says nothing: each command's --help, and so
    the reference, says what every option does."""
    silent = [
        line.split(" | ")[0]
        for line in hook.cli_markdown().splitlines()
        if line.startswith("| `-") and re.search(r"\|\s*\|$", line)
    ]
    assert not silent, f"options without help: {silent}"
