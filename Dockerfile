# coroflow image: API, worker and migrations (one image, the command picks the role).
# Slim, non-root, dependencies installed from uv.lock only (--frozen).

FROM python:3.11-slim AS build
ENV UV_COMPILE_BYTECODE=1 UV_LINK_MODE=copy UV_PROJECT_ENVIRONMENT=/opt/venv UV_PYTHON_DOWNLOADS=never
RUN pip install --no-cache-dir "uv>=0.5,<1"
# Same path as the runtime stage: the project is installed editable (a .pth to the
# source), so the migrations and solver data are found beside the code.
WORKDIR /srv/coroflow
COPY pyproject.toml uv.lock README.md ./
RUN uv sync --frozen --no-dev --no-install-project
COPY app ./app
COPY worker ./worker
COPY solver ./solver
COPY research ./research
COPY cli ./cli
RUN uv sync --frozen --no-dev

FROM python:3.11-slim
ENV PATH=/opt/venv/bin:$PATH \
    PYTHONUNBUFFERED=1 \
    PYTHONDONTWRITEBYTECODE=1 \
    NUMBA_CACHE_DIR=/tmp/numba-cache \
    MPLCONFIGDIR=/tmp/matplotlib \
    COROFLOW_HOST=0.0.0.0 \
    COROFLOW_PORT=8000
RUN useradd --system --uid 10001 --create-home --home-dir /home/coroflow coroflow
WORKDIR /srv/coroflow
COPY --from=build /opt/venv /opt/venv
COPY app ./app
COPY worker ./worker
COPY solver ./solver
COPY research ./research
COPY cli ./cli
COPY migrations ./migrations
COPY alembic.ini ./
RUN mkdir -p var && chown coroflow:coroflow var
USER coroflow
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s \
  CMD ["python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4)"]
CMD ["coroflow", "serve", "--no-worker", "--no-migrate"]
