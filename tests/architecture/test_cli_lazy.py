"""The ``coroflow`` root group loads its commands lazily (:mod:`cli.main`).

``coroflow --help`` must list every command without importing any of them (nor the
numerical or service stacks), and the listing must be the one click would write from
the commands themselves. What is imported is asserted, never how long it takes.
"""

from __future__ import annotations

import inspect
import subprocess
import sys
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from cli.main import COMMANDS, LazyGroup, load_command, main

REPO = Path(__file__).resolve().parents[2]
HEAVY = {"numpy", "scipy", "numba", "matplotlib", "fastapi", "celery", "sqlalchemy", "uvicorn"}
OURS_BELOW_CLI = {"solver", "app", "worker", "research"}


def imported_modules(*args: str) -> set[str]:
    """The modules ``python -m cli ARGS`` imports (from ``-X importtime``); checks exit 0."""
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "cli", *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    names = set()
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            name = line.rsplit("|", 1)[1].strip()
            if name != "package":  # the header line
                names.add(name)
    assert "click" in names  # the parse saw the imports
    return names


def _tops(names: set[str]) -> set[str]:
    return {n.split(".", 1)[0] for n in names}


def _first_paragraph(text: str) -> str:
    return " ".join(inspect.cleandoc(text).split("\n\n", 1)[0].split())


def test_root_help_imports_no_command() -> None:
    names = imported_modules("--help")
    assert not _tops(names) & (HEAVY | {"pydantic"}), sorted(_tops(names) & HEAVY)
    assert not _tops(names) & OURS_BELOW_CLI, sorted(
        n for n in names if n.split(".")[0] in OURS_BELOW_CLI
    )
    # `-m cli` runs cli/__main__.py as __main__; it imports cli.main and nothing else of cli
    assert sorted(n for n in names if n.startswith("cli.")) == ["cli.main"]


@pytest.mark.parametrize(
    "args",
    [
        ["estimate", "--help"],
        ["network", "run", "--help"],
        ["axisym", "steady", "--help"],
        ["axisym", "grid-study", "--help"],
        ["study", "seed", "--help"],
        ["serve", "--help"],
        ["keys", "create", "--help"],
    ],
    ids=" ".join,
)
def test_command_help_imports_no_numerics_nor_service(args: list[str]) -> None:
    names = imported_modules(*args)
    assert not _tops(names) & HEAVY, sorted(_tops(names) & HEAVY)


def test_the_help_strings_are_the_commands_docstrings() -> None:
    for name, lazy in COMMANDS.items():
        cmd = load_command(lazy.target)
        assert cmd.short_help is None, name  # the listing comes from the docstring
        assert lazy.short_help == _first_paragraph(cmd.help or ""), name


def test_the_listing_is_the_one_click_writes_from_the_commands() -> None:
    eager = click.Group(
        name=main.name,
        commands={name: load_command(lazy.target) for name, lazy in COMMANDS.items()},
        params=main.params,
        help=main.help,
        context_settings=main.context_settings,
    )
    runner = CliRunner()
    lazy_help = runner.invoke(main, ["--help"], prog_name="coroflow")
    eager_help = runner.invoke(eager, ["--help"], prog_name="coroflow")
    assert lazy_help.exit_code == eager_help.exit_code == 0
    assert lazy_help.output == eager_help.output
    for name in COMMANDS:
        assert f"\n  {name} " in lazy_help.output


def test_every_command_resolves_and_unknown_ones_fail() -> None:
    assert isinstance(main, LazyGroup)
    ctx = click.Context(main, info_name="coroflow")
    assert main.list_commands(ctx) == sorted(COMMANDS)
    for name in COMMANDS:
        assert isinstance(main.get_command(ctx, name), click.Command), name
    assert main.get_command(ctx, "nosuch") is None
    res = CliRunner().invoke(main, ["nosuch"], prog_name="coroflow")
    assert res.exit_code == 2 and "No such command 'nosuch'" in res.output


def test_the_console_script_points_at_the_lazy_group() -> None:
    from importlib.metadata import entry_points

    (script,) = [ep for ep in entry_points(group="console_scripts") if ep.name == "coroflow"]
    assert script.value == "cli.main:main"
    assert script.load() is main
