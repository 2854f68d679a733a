"""CLI commands of the service: ``coroflow serve | worker | migrate | requeue | keys``.

Each command imports the service (settings, database, uvicorn, celery) when it runs.
"""

from __future__ import annotations

import os
import signal
import sys

import click


@click.command()
@click.option("--host", default=None, help="Bind address (default COROFLOW_HOST).")
@click.option("--port", type=int, default=None, help="Port (default COROFLOW_PORT).")
@click.option(
    "--worker/--no-worker",
    "with_worker",
    default=True,
    show_default=True,
    help="Also start and supervise a Celery worker and beat (restarted if they die).",
)
@click.option(
    "--migrate/--no-migrate",
    "run_migrations",
    default=None,
    help="Run `alembic upgrade head` first (default COROFLOW_RUN_MIGRATIONS_ON_START).",
)
def serve(
    host: str | None, port: int | None, with_worker: bool, run_migrations: bool | None
) -> None:
    """Start the API and dashboard (and by default a supervised worker and beat),
    migrating the database first; SIGTERM or Ctrl-C stops them all."""
    import uvicorn

    from app.migrate import upgrade
    from app.settings import get_settings

    settings = get_settings()
    settings.ensure_local_dirs()
    # SIGTERM and SIGINT end uvicorn gracefully (its own handlers while it runs), then
    # come back here instead of killing serve, so that the children are stopped too
    stop_requested: list[int] = []

    def _requested(sig: int, _frame: object) -> None:
        stop_requested.append(sig)

    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, _requested)
    if run_migrations if run_migrations is not None else settings.run_migrations_on_start:
        upgrade(settings.database_url)
    supervisor = None
    if with_worker:
        from cli.supervisor import Child, Supervisor

        beat_file = os.path.join("var", "celerybeat-schedule")
        os.makedirs("var", exist_ok=True)
        supervisor = Supervisor(
            [
                Child("worker", [sys.executable, "-m", "cli", "worker"]),
                Child(
                    "beat",
                    [
                        sys.executable,
                        "-m",
                        "celery",
                        "-A",
                        "worker.celery_app:celery",
                        "beat",
                        f"--schedule={beat_file}",
                        f"--loglevel={settings.log_level.upper()}",
                    ],
                ),
            ],
            restart_delay_s=settings.supervisor_restart_delay_s,
        )
        supervisor.start()
    try:
        click.echo(
            f"coroflow API on http://{host or settings.host}:{port or settings.port} "
            f"(dashboard /dashboard, docs /docs)"
        )
        if not stop_requested:
            uvicorn.run(
                "app.main:create_app",
                factory=True,
                host=host or settings.host,
                port=port or settings.port,
                log_level=settings.log_level,
            )
    finally:
        if supervisor is not None:
            supervisor.stop()


@click.command(context_settings={"ignore_unknown_options": True})
@click.option(
    "--beat/--no-beat",
    default=False,
    show_default=True,
    help="Embed the beat scheduler (stale-case sweep); run it on ONE worker only.",
)
@click.option(
    "--concurrency", type=int, default=None, help="Processes (default COROFLOW_WORKER_CONCURRENCY)."
)
@click.argument("celery_args", nargs=-1, type=click.UNPROCESSED)
def worker(beat: bool, concurrency: int | None, celery_args: tuple[str, ...]) -> None:
    """Start a Celery worker for case tasks (extra arguments go to `celery worker`)."""
    from app.settings import get_settings

    settings = get_settings()
    from worker.celery_app import celery

    argv = [
        "worker",
        f"--queues={settings.queue},{settings.control_queue}",
        f"--concurrency={concurrency or settings.worker_concurrency}",
        f"--loglevel={settings.log_level.upper()}",
    ]
    if beat:
        beat_file = os.path.join("var", "celerybeat-schedule")
        os.makedirs("var", exist_ok=True)
        argv += ["--beat", f"--schedule={beat_file}"]
    celery.worker_main([*argv, *celery_args])


@click.command()
@click.option("--revision", default="head", show_default=True)
def migrate(revision: str) -> None:
    """Apply the database migrations (alembic upgrade)."""
    from app.migrate import upgrade
    from app.settings import get_settings

    settings = get_settings()
    settings.ensure_local_dirs()
    upgrade(settings.database_url, revision)
    click.echo(f"database at {revision}")


@click.command()
def requeue() -> None:
    """Enqueue again the cases stuck in 'queued', and resume (or fail) the running cases
    whose lease expired (the worker also does both at start-up, and beat periodically)."""
    from app.cases import requeue_stale
    from app.db import session_scope
    from app.queue import CeleryEnqueuer
    from app.settings import get_settings
    from worker.reaper import reap

    settings = get_settings()
    enqueuer = CeleryEnqueuer(settings)
    with session_scope(settings.database_url) as session:
        n = requeue_stale(session, enqueuer, older_than_s=settings.requeue_after_s)
    reaped = reap(settings, enqueuer)
    click.echo(f"re-enqueued {n} case(s)")
    click.echo(
        f"reaper: {len(reaped.resumed)} resumed, {len(reaped.failed)} failed, "
        f"{len(reaped.resent)} re-sent (message lost)"
    )


@click.group()
def keys() -> None:
    """Create, revoke and list tenant API keys (stored hashed)."""


@keys.command("create")
@click.option("--tenant", required=True, help="Tenant (hospital) name; created on first use.")
def keys_create(tenant: str) -> None:
    """Issue a key; the token is printed once and cannot be recovered."""
    from app import keys as k
    from app.db import session_scope
    from app.settings import get_settings

    with session_scope(get_settings().database_url) as session:
        issued = k.create_key(session, tenant)
    click.echo(f"key id: {issued.key_id}", err=True)
    click.echo(f"tenant: {issued.tenant}", err=True)
    click.echo(issued.token)


@keys.command("revoke")
@click.argument("key_id")
def keys_revoke(key_id: str) -> None:
    """Revoke a key by its id."""
    from app import keys as k
    from app.db import session_scope
    from app.settings import get_settings

    with session_scope(get_settings().database_url) as session:
        ok = k.revoke_key(session, key_id)
    if not ok:
        raise click.ClickException(f"no active key {key_id}")
    click.echo(f"revoked {key_id}")


@keys.command("list")
def keys_list() -> None:
    """List keys (id, tenant, created, revoked); never the secrets."""
    from app import keys as k
    from app.db import session_scope
    from app.settings import get_settings

    with session_scope(get_settings().database_url) as session:
        rows = k.list_keys(session)
    for r in rows:
        revoked = r.revoked_at.isoformat() if r.revoked_at else "active"
        click.echo(f"{r.key_id}\t{r.tenant}\t{r.created_at.isoformat()}\t{revoked}")
