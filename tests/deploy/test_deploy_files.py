"""The Dockerfile and docker-compose.yml, checked without a Docker engine: every command
they run exists in the project (and parses), every setting they pass is a field of
:class:`app.settings.Settings` with a valid value, and the compose topology is the one
the README documents (one-shot migration, scalable workers, health checks)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import click
import pytest
import yaml

from app.settings import Settings
from cli.main import main as coroflow_cli

REPO = Path(__file__).resolve().parents[2]
PREFIX = "COROFLOW_"
FIELDS = {PREFIX + name.upper() for name in Settings.model_fields}
OUR_IMAGE = "coroflow:latest"
API_PATHS = {"/healthz", "/readyz"}


# ---------------------------------------------------------------- helpers


def dockerfile_instructions() -> list[tuple[str, str]]:
    text = (REPO / "Dockerfile").read_text()
    text = re.sub(r"\\\n", " ", text)  # join continuation lines
    out = []
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            op, _, rest = line.partition(" ")
            out.append((op.upper(), rest.strip()))
    return out


def exec_form(value: str | list) -> list[str]:
    if isinstance(value, list):
        return [str(v) for v in value]
    value = value.strip()
    if value.startswith("["):
        return [str(v) for v in yaml.safe_load(value)]
    return shlex.split(value)


def env_pairs(rest: str) -> dict[str, str]:
    return dict(tok.split("=", 1) for tok in shlex.split(rest))


def resolve_click(group: click.Group, args: list[str]) -> None:
    """Parse ``args`` against the click command tree (raises on unknown command/option)."""
    cmd: click.Command = group
    name = "coroflow"
    parent = None
    rest = list(args)
    while isinstance(cmd, click.Group):
        ctx = click.Context(cmd, info_name=name, parent=parent)
        assert rest, f"{name}: a sub-command is needed"
        name, rest = rest[0], rest[1:]
        sub = cmd.get_command(ctx, name)
        assert sub is not None, f"no command {name!r} in {ctx.command_path}"
        cmd, parent = sub, ctx
    cmd.make_context(name, rest, parent=parent)


def check_command(argv: list[str]) -> None:
    """A command our image runs: coroflow, celery (our app), or python -c (a probe)."""
    if argv[0] == "coroflow":
        resolve_click(coroflow_cli, argv[1:])
    elif argv[0] == "celery":
        assert argv[1] == "-A", argv
        module, _, attr = argv[2].partition(":")
        import importlib

        from celery import Celery

        app = getattr(importlib.import_module(module), attr or "celery")
        assert isinstance(app, Celery)
        from celery.bin.celery import celery as celery_cli

        sub = argv[3]
        assert celery_cli.get_command(click.Context(celery_cli), sub) is not None, sub
    elif argv[0] == "python" and argv[1] == "-c":
        compile(argv[2], "<probe>", "exec")
        paths = re.findall(r"http://127\.0\.0\.1:8000(/[a-z]+)", argv[2])
        assert paths and set(paths) <= API_PATHS, paths
    else:
        pytest.fail(f"unknown command in our image: {argv}")


def shell_command(s: str) -> list[str]:
    return shlex.split(s.replace("$$", "$"))


# ---------------------------------------------------------------- Dockerfile


def test_dockerfile_is_slim_non_root_and_installs_from_the_lock():
    ins = dockerfile_instructions()
    froms = [rest for op, rest in ins if op == "FROM"]
    assert froms and all(f.split()[0] == "python:3.11-slim" for f in froms)
    final = ins[max(i for i, (op, _) in enumerate(ins) if op == "FROM") :]
    users = [rest for op, rest in final if op == "USER"]
    assert users and users[-1] not in ("root", "0")
    runs = " ".join(rest for op, rest in ins if op == "RUN")
    assert "uv sync --frozen --no-dev" in runs


def test_dockerfile_copies_only_what_exists_and_sets_only_known_settings():
    for op, rest in dockerfile_instructions():
        if op == "COPY" and "--from=" not in rest:
            *sources, _dest = shlex.split(rest)
            for src in sources:
                assert (REPO / src).exists(), f"COPY {src}: not in the repository"
        if op == "ENV":
            for name, value in env_pairs(rest).items():
                if name.startswith(PREFIX):
                    assert name in FIELDS, f"Dockerfile ENV {name} is not a setting"
                    Settings(**{name[len(PREFIX) :].lower(): value})


def test_dockerfile_commands_exist():
    for op, rest in dockerfile_instructions():
        if op == "CMD":
            check_command(exec_form(rest))
        if op == "HEALTHCHECK":
            check_command(exec_form(rest.split("CMD", 1)[1]))


def test_dockerignore_keeps_the_build_context_small():
    ignored = (REPO / ".dockerignore").read_text().split()
    for entry in (".git", ".venv", "var"):
        assert entry in ignored


# ---------------------------------------------------------------- compose


@pytest.fixture(scope="module")
def compose() -> dict:
    return yaml.safe_load((REPO / "docker-compose.yml").read_text())


def ours(compose) -> dict[str, dict]:
    return {n: s for n, s in compose["services"].items() if s.get("image") == OUR_IMAGE}


def interpolate(value: str) -> str:
    """Compose's ${VAR:-default} with the default (no environment here)."""
    return re.sub(r"\$\{[A-Z_]+:-([^}]*)\}", r"\1", str(value))


def test_compose_has_the_documented_services_and_health_checks(compose):
    services = compose["services"]
    assert {"postgres", "redis", "migrate", "api", "worker", "beat"} <= set(services)
    for name in ("postgres", "redis", "api", "worker"):
        assert "healthcheck" in services[name], name
    assert services["migrate"]["restart"] == "no"
    assert "build" in services["migrate"]
    for name in ("api", "worker", "beat"):
        deps = services[name]["depends_on"]
        assert deps["migrate"]["condition"] == "service_completed_successfully", name
    worker = services["worker"]
    # scalable with --scale worker=N: no fixed name, no host port
    assert "container_name" not in worker and "ports" not in worker


def test_compose_commands_exist_in_the_project(compose):
    for svc in ours(compose).values():
        check_command(exec_form(svc["command"]))
        hc = svc.get("healthcheck", {}).get("test")
        if hc:
            kind, *rest = hc
            check_command(shell_command(rest[0]) if kind == "CMD-SHELL" else rest)


def test_compose_passes_only_settings_the_service_reads(compose):
    services = compose["services"]
    pg_env = services["postgres"]["environment"]
    for name, svc in ours(compose).items():
        env = {k: interpolate(v) for k, v in svc["environment"].items()}
        unknown = set(env) - FIELDS
        assert not unknown, f"{name}: not settings of the service: {sorted(unknown)}"
        settings = Settings(**{k[len(PREFIX) :].lower(): v for k, v in env.items()})
        # the server URLs point at the compose services, never at the embedded defaults
        db = settings.database_url
        assert db.startswith("postgresql+psycopg://"), name
        assert f"@postgres:5432/{pg_env['POSTGRES_DB']}" in db
        assert db.split("://", 1)[1].startswith(pg_env["POSTGRES_USER"] + ":")
        for url in (settings.broker_url, settings.result_backend):
            assert url.startswith("redis://redis:6379/"), (name, url)
