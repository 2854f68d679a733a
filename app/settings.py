"""The one settings class of the service (environment variables, prefix ``COROFLOW_``).

Defaults are embedded and need no server: a SQLite file database and kombu's
SQLAlchemy transport on a SQLite file as the Celery broker, both under ``./var/``.
Production sets PostgreSQL and Redis URLs (see README, "Configuration").
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

VAR_DIR = Path("var")


class Settings(BaseSettings):
    """Service configuration. Every field is read from ``COROFLOW_<FIELD_NAME>``."""

    model_config = SettingsConfigDict(env_prefix="COROFLOW_", extra="ignore")

    database_url: str = Field(
        default=f"sqlite:///{VAR_DIR}/coroflow.sqlite",
        description="SQLAlchemy URL of the database (postgresql+psycopg://... in production).",
    )
    broker_url: str = Field(
        default=f"sqla+sqlite:///{VAR_DIR}/broker.sqlite",
        description="Celery broker URL (redis://... in production).",
    )
    result_backend: str = Field(
        default=f"db+sqlite:///{VAR_DIR}/celery-results.sqlite",
        description="Celery result backend, needed by the chord that joins the 2D runs.",
    )
    queue: str = Field(default="coroflow", description="Celery queue the case tasks go to.")
    task_soft_time_limit_s: int = Field(
        default=1800, ge=10, description="Soft time limit of one task, s (the case fails)."
    )
    task_time_limit_s: int = Field(
        default=2100, ge=20, description="Hard time limit of one task, s (worker process killed)."
    )
    visibility_timeout_s: int | None = Field(
        default=None,
        description="Redis visibility timeout, s; default hard limit + 600. Must exceed it.",
    )
    task_max_retries: int = Field(
        default=5, ge=0, description="Retries of a task on transient (DB/broker) errors."
    )
    requeue_after_s: int = Field(
        default=21600,
        ge=60,
        description=(
            "A case sent this long ago and still not started is sent again (its old "
            "message is then ignored and the case goes to the back of the queue): set "
            "it above the longest queue wait you expect."
        ),
    )
    requeue_interval_s: int = Field(
        default=300, ge=10, description="Period of the stale-case re-enqueue sweep (beat), s."
    )
    worker_concurrency: int = Field(
        default=1, ge=1, description="Processes per worker (each runs one task at a time)."
    )
    host: str = Field(default="127.0.0.1", description="Address the API binds to.")
    port: int = Field(default=8000, ge=1, le=65535, description="Port the API binds to.")
    run_migrations_on_start: bool = Field(
        default=True, description="`coroflow serve` runs `alembic upgrade head` before starting."
    )
    secure_cookies: bool = Field(
        default=False, description="Mark the dashboard cookie Secure (set behind HTTPS)."
    )
    # --- limits, security headers, API docs (issue 10; docs/security.md) ---
    max_body_bytes: int = Field(
        default=1_048_576,
        ge=1024,
        description="Largest request body, bytes; a larger one is a 413 before it is parsed.",
    )
    submission_rate_limit: int = Field(
        default=60,
        ge=0,
        description="Cases one tenant may submit per submission_rate_window_s (0: no limit).",
    )
    submission_rate_window_s: int = Field(
        default=60, ge=1, description="Window of the per-tenant submission rate limit, s."
    )
    max_unfinished_cases: int = Field(
        default=100,
        ge=0,
        description="Queued + running cases one tenant may have at once (0: no limit).",
    )
    behind_tls: bool = Field(
        default=False,
        description="The service is reached over HTTPS (a TLS proxy): send HSTS on every response.",
    )
    openapi_docs: bool = Field(
        default=True, description="Serve /docs, /redoc and /openapi.json (false: 404)."
    )
    log_level: str = Field(default="info", description="Log level of API and worker.")

    # --- reliability (issue 10): leases, reaper, dispatcher, broker and database
    # timeouts, worker registry, supervision (docs/reliability.md) ---
    lease_s: float = Field(
        default=60.0,
        ge=2.0,
        description=(
            "Lease of a running case, s: its worker renews it every lease/3 while a stage "
            "runs; past it the reaper resumes the case (or fails it after max_attempts)."
        ),
    )
    max_attempts: int = Field(
        default=3, ge=1, description="Worker losses of one case before it is failed."
    )
    reaper_interval_s: float = Field(
        default=15.0,
        ge=0.5,
        description="Period of the reaper (expired leases, messages the broker lost), s.",
    )
    lost_message_after_s: float = Field(
        default=20.0,
        ge=1.0,
        description=(
            "A queued case sent this long ago whose message the broker no longer holds is "
            "sent again by the reaper, s."
        ),
    )
    dispatch_interval_s: float = Field(
        default=5.0, ge=0.1, description="Period of the API's dispatcher scan, s."
    )
    broker_timeout_s: float = Field(
        default=2.0,
        gt=0.0,
        description="Socket and connect timeout of every broker call (publish, ping), s.",
    )
    database_timeout_s: int = Field(
        default=5, ge=1, description="Connect timeout (and pool wait) of the database, s."
    )
    worker_heartbeat_s: float = Field(
        default=10.0, ge=0.2, description="Period of a worker's row in `workers`, s."
    )
    worker_stale_s: float = Field(
        default=30.0,
        ge=1.0,
        description="A worker row older than this is dead (`/readyz` needs a live one), s.",
    )
    readyz_requires_worker: bool = Field(
        default=True, description="`/readyz` says 503 when no worker is alive."
    )
    supervisor_restart_delay_s: float = Field(
        default=1.0, ge=0.0, description="`coroflow serve`: pause before restarting a child, s."
    )

    @property
    def control_queue(self) -> str:
        """Queue of finalize, the sweep and the reaper; every worker consumes it too."""
        return f"{self.queue}.control"

    # --- dashboard sessions and logs (docs/security-dashboard.md) ---
    log_format: Literal["json", "text"] = Field(
        default="json", description="Log lines of API and worker: JSON lines or plain text."
    )
    dashboard_idle_timeout_s: int = Field(
        default=1800, ge=60, description="A dashboard session unused this long expires, s."
    )
    dashboard_absolute_timeout_s: int = Field(
        default=28800, ge=60, description="A dashboard session expires this long after login, s."
    )
    dashboard_rotate_after_s: int = Field(
        default=900,
        ge=10,
        description="A dashboard session older than this gets a new id (the old one dies), s.",
    )
    dashboard_allowed_origins: str = Field(
        default="",
        description=(
            "Comma-separated origins (https://host[:port]) allowed to POST the dashboard's "
            "login and logout besides the request's own host."
        ),
    )
    dashboard_allow_missing_origin: bool = Field(
        default=False,
        description="Accept a dashboard login/logout POST that has neither Origin nor Referer.",
    )
    # --- end dashboard sessions and logs ---

    @model_validator(mode="after")
    def _limits_ordered(self) -> Settings:
        if self.task_soft_time_limit_s >= self.task_time_limit_s:
            raise ValueError("task_soft_time_limit_s must be below task_time_limit_s")
        if self.visibility_timeout_s is not None and (
            self.visibility_timeout_s <= self.task_time_limit_s
        ):
            raise ValueError("visibility_timeout_s must exceed task_time_limit_s")
        return self

    @property
    def effective_visibility_timeout_s(self) -> int:
        """Redis visibility timeout: above the hard limit so a running task is never redelivered."""
        return self.visibility_timeout_s or self.task_time_limit_s + 600

    def ensure_local_dirs(self) -> None:
        """Create the folder of SQLite files named by the URLs (embedded defaults)."""
        for url in (self.database_url, self.broker_url, self.result_backend):
            if "sqlite:///" in url:
                path = url.split("sqlite:///", 1)[1].split("?", 1)[0]
                if path and path != ":memory:":
                    Path(path).parent.mkdir(parents=True, exist_ok=True)


@lru_cache
def get_settings() -> Settings:
    """The process's settings (cached; tests build their own ``Settings``)."""
    return Settings()
