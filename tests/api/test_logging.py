"""Structured logs (app/logging_setup.py, worker/logging_signals.py): JSON lines with
timestamp, level, logger, message and the case id, tenant, task and stage when known;
a text format; uvicorn's loggers through the same handler; and no secret in any line:
API keys, session tokens and the X-API-Key / Cookie headers are redacted, checked on
a real uvicorn server at trace level (which prints every request's headers) serving
requests that carry a key, a login form with the key and a session cookie."""

from __future__ import annotations

import io
import json
import logging
import re
import socket
import threading
import time
from collections.abc import Iterator

import httpx
import pytest
import uvicorn
from fastapi import Request

from app.logging_setup import (
    UVICORN_LOGGERS,
    current_log_context,
    log_context,
    redact,
    setup_logging,
)
from app.main import create_app
from tests.api.helpers import example_case

KEY = "cf_0123456789abcdef_Zx9-Qw_ErTy12345678901234567890123456789abcd"
SESSION = "cfs_" + "S3cr3t-_" * 5 + "abc"


@pytest.fixture
def logs() -> Iterator[io.StringIO]:
    """The one handler, writing to a buffer; the default handler back afterwards."""
    buf = io.StringIO()
    setup_logging("info", "json", stream=buf)
    yield buf
    setup_logging("info", "json")
    for name in UVICORN_LOGGERS:
        logging.getLogger(name).setLevel(logging.NOTSET)


def lines(buf: io.StringIO) -> list[dict]:
    return [json.loads(line) for line in buf.getvalue().splitlines() if line.strip()]


# --- format and context ---------------------------------------------------------------


def test_json_lines_carry_the_context_fields_when_known(logs):
    log = logging.getLogger("coroflow.test")
    log.info("before")
    with log_context(case_id="c-1", tenant_id="t-1"), log_context(task="coroflow.oned"):
        log.warning("inside %s", "the stage", extra={"stage": "oned"})
    log.info("after")
    before, inside, after = lines(logs)
    assert set(before) == {"timestamp", "level", "logger", "message"}
    assert before["level"] == "INFO" and before["logger"] == "coroflow.test"
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}\+00:00", before["timestamp"])
    assert inside["message"] == "inside the stage" and inside["level"] == "WARNING"
    assert (inside["case_id"], inside["tenant_id"], inside["task"], inside["stage"]) == (
        "c-1",
        "t-1",
        "coroflow.oned",
        "oned",
    )
    assert "case_id" not in after and current_log_context() == {}


def test_text_format(capsys):
    buf = io.StringIO()
    try:
        setup_logging("debug", "text", stream=buf)
        with log_context(case_id="c-2"):
            logging.getLogger("coroflow.test").debug("hello %s", KEY)
    finally:
        setup_logging("info", "json")
    line = buf.getvalue().strip()
    assert re.fullmatch(
        r"\S+ \S+ DEBUG coroflow\.test \[case_id=c-2\] hello cf_0123456789abcdef_\[REDACTED\]",
        line,
    ), line


def test_one_handler_however_often_installed():
    from app.logging_setup import _CoroflowHandler

    for _ in range(3):
        setup_logging("info", "json")
    assert sum(isinstance(h, _CoroflowHandler) for h in logging.getLogger().handlers) == 1


# --- redaction -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    [
        f"login with {KEY}",
        f"headers {{'x-api-key': '{KEY}', 'host': 'h'}}",
        f"[(b'host', b'h'), (b'x-api-key', b'{KEY}'), (b'cookie', b'coroflow_session={SESSION}')]",
        f"X-API-Key: {KEY}",
        f"Cookie: coroflow_session={SESSION}; other=1",
        f"set-cookie={SESSION}",
        f'{{"X-API-Key": "{KEY}"}}',
        f"[SQL: SELECT ...] [parameters: ('{KEY}',)]",
        f"session {SESSION} rotated",
    ],
)
def test_redact_removes_keys_tokens_and_secret_headers(text):
    out = redact(text)
    assert KEY not in out and SESSION not in out
    assert "Zx9-Qw" not in out and "S3cr3t" not in out
    assert "[REDACTED]" in out


def test_redact_keeps_what_is_no_secret():
    assert redact("no cookie, redirecting to login") == "no cookie, redirecting to login"
    assert (
        redact("key cf_0123456789abcdef_x revoked") == "key cf_0123456789abcdef_[REDACTED] revoked"
    )
    assert redact("case 3f2a-11 failed: oned") == "case 3f2a-11 failed: oned"
    assert redact("redis://:hunter2@redis:6379/0") == "redis://:[REDACTED]@redis:6379/0"


def test_exceptions_and_arguments_are_redacted(logs):
    log = logging.getLogger("coroflow.test")
    try:
        raise ValueError(f"bad token {KEY} in cookie coroflow_session={SESSION}")
    except ValueError:
        log.exception("request failed for %s", {"X-API-Key": KEY})
    log.error("stack", stack_info=True, extra={"case_id": "c-3"})
    out = logs.getvalue()
    assert KEY not in out and SESSION not in out and "Zx9-Qw" not in out
    first = lines(logs)[0]
    assert "ValueError: bad token cf_0123456789abcdef_[REDACTED]" in first["exception"]


# --- a real server at trace level ------------------------------------------------------


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_requests_with_a_key_leave_no_secret_in_the_server_logs(
    logs, settings, enqueuer, tenant_key
):
    app = create_app(settings, enqueuer)
    setup_logging("info", "json", stream=logs)  # create_app installed the stderr one

    async def log_the_request(request: Request) -> dict[str, str]:
        """What a careless handler or debug hook does: log the whole request."""
        request_log = logging.getLogger("coroflow.test.request")
        request_log.info("headers %s", dict(request.headers))
        request_log.info("scope %s", request.scope)
        request_log.info("cookies %s, key %s", request.cookies, request.headers.get("x-api-key"))
        return {}

    app.add_api_route("/v1/debug-echo", log_the_request)
    port = free_port()
    server = uvicorn.Server(
        uvicorn.Config(app, host="127.0.0.1", port=port, log_level="trace", log_config=None)
    )
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    try:
        deadline = time.monotonic() + 20
        while not server.started:
            assert time.monotonic() < deadline and thread.is_alive(), "uvicorn did not start"
            time.sleep(0.05)
        base = f"http://127.0.0.1:{port}"
        with httpx.Client(base_url=base, timeout=10) as c:
            auth = {"X-API-Key": tenant_key}
            case_id = c.post("/v1/cases", json=example_case(), headers=auth).json()["id"]
            assert c.get(f"/v1/cases/{case_id}", headers=auth).status_code == 200
            assert c.get("/v1/cases", headers={"X-API-Key": tenant_key + "x"}).status_code == 401
            r = c.post(
                "/dashboard/login",
                data={"api_key": tenant_key},
                headers={"Origin": base},
                follow_redirects=False,
            )
            assert r.status_code == 303
            token = re.search(r"coroflow_session=([^;]+)", r.headers["set-cookie"]).group(1)
            cookie = {"Cookie": f"coroflow_session={token}"}
            assert c.get("/dashboard", headers=cookie).status_code == 200
            assert c.get("/v1/debug-echo", headers={**auth, **cookie}).status_code == 200
    finally:
        server.should_exit = True
        thread.join(timeout=20)
    out = logs.getvalue()
    secret = tenant_key.split("_", 2)[2]
    assert tenant_key not in out and secret not in out
    assert token not in out and token[4:] not in out
    records = lines(logs)
    # the request was logged, headers and all, with the secret values redacted
    logged = [r["message"] for r in records if r["logger"] == "coroflow.test.request"]
    assert len(logged) == 3 and all("[REDACTED]" in m for m in logged)
    assert "'x-api-key': '[REDACTED]'" in logged[0] and "'cookie': '[REDACTED]'" in logged[0]
    assert "(b'x-api-key', b'[REDACTED]')" in logged[1]
    assert any(r["logger"] == "uvicorn.asgi" for r in records)  # trace lines came through
    # uvicorn's access lines go through the same handler with the request's context
    access = [r for r in records if r["logger"] == "uvicorn.access"]
    assert access, "no access lines"
    status = next(r for r in access if f"/v1/cases/{case_id}" in r["message"])
    assert status["case_id"] == case_id and status.get("tenant_id")
    assert any(
        r.get("tenant_id") == status["tenant_id"] and "/dashboard " in r["message"] + " "
        for r in access
    )


# --- the worker --------------------------------------------------------------------------


def test_the_worker_installs_the_one_handler_through_celerys_signal(capsys):
    from celery.signals import setup_logging as celery_setup_logging

    import worker.celery_app  # noqa: F401  (connects worker/logging_signals.py)
    from app.logging_setup import _CoroflowHandler

    root = logging.getLogger()
    try:
        for h in [h for h in root.handlers if isinstance(h, _CoroflowHandler)]:
            root.removeHandler(h)
        celery_setup_logging.send(
            sender=None, loglevel="WARNING", logfile=None, format="", colorize=False
        )
        assert sum(isinstance(h, _CoroflowHandler) for h in root.handlers) == 1
        assert root.level == logging.WARNING
        logging.getLogger("celery.worker").warning("worker up, broker %s", "redis://:pw@r:6379/0")
        err = capsys.readouterr().err.strip().splitlines()[-1]
        assert json.loads(err)["message"] == "worker up, broker redis://:[REDACTED]@r:6379/0"
    finally:
        setup_logging("info", "json")


def test_a_stage_runs_with_its_case_task_and_stage_in_the_log_context(logs):
    from worker import tasks
    from worker.logging_signals import stage_log_context

    assert hasattr(tasks._run_stage, "__wrapped__"), "_run_stage is not decorated"

    class Request:
        id = "task-42"

    class FakeTask:
        name = "coroflow.axisym"
        request = Request()

    @stage_log_context
    def run(task: object, case_id: str, stage: str, compute: object) -> str:
        logging.getLogger("worker.tasks").warning("case %s failed: boom", case_id)
        return "failed"

    assert run(FakeTask(), "case-7", "axisym:casson", None) == "failed"
    (line,) = lines(logs)
    assert (line["case_id"], line["task"], line["task_id"], line["stage"]) == (
        "case-7",
        "coroflow.axisym",
        "task-42",
        "axisym:casson",
    )
    assert current_log_context() == {}
