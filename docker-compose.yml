# pibench platform: `docker compose up -d --build`, more workers: `docker compose up -d --scale worker=4`.
# Needs PIBENCH_DB_PASSWORD (e.g. in .env beside this file). See docs/deployment.md.
name: pibench

x-pibench-build: &pibench-build
  context: .
  target: service

# Settings shared by the api and the workers (app/core/config.py, app/jobs/celery_app.py).
x-pibench-env: &pibench-env
  PIBENCH_DATA_DIR: /data
  PIBENCH_DATABASE_URL: postgresql+psycopg://pibench:${PIBENCH_DB_PASSWORD:?set PIBENCH_DB_PASSWORD}@db:5432/pibench
  PIBENCH_JOB_BACKEND: celery
  PIBENCH_CELERY_BROKER_URL: redis://broker:6379/0
  # the worker runs each PI as a local subprocess inside its own (hardened) container: no Docker socket
  PIBENCH_RUNNER: local
  PIBENCH_JOB_TIMEOUT: "600"
  PIBENCH_JOB_MEMORY_BYTES: "2147483648"

# Hardening shared by the pibench containers: read-only root, no capabilities, no privilege gain.
x-pibench-hardening: &pibench-hardening
  read_only: true
  tmpfs:
    - /tmp:size=1g,mode=1777
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]
  init: true
  restart: unless-stopped

services:
  db:
    image: postgres:16.4-bookworm
    environment:
      POSTGRES_USER: pibench
      POSTGRES_DB: pibench
      POSTGRES_PASSWORD: ${PIBENCH_DB_PASSWORD:?set PIBENCH_DB_PASSWORD}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U pibench -d pibench"]
      interval: 5s
      timeout: 5s
      retries: 12
      start_period: 10s
    restart: unless-stopped

  broker:
    image: redis:7.4.1-bookworm
    # append-only file: queued PI jobs survive a broker restart (the database can re-queue them too)
    command: ["redis-server", "--appendonly", "yes", "--save", ""]
    volumes:
      - brokerdata:/data
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 12
    restart: unless-stopped

  api:
    build: *pibench-build
    image: pibench:0.1.0
    <<: *pibench-hardening
    # `pibench serve` applies the Alembic migrations before it listens (app/db/migrate.py)
    command: ["pibench", "serve", "--host", "0.0.0.0", "--port", "8000"]
    environment:
      <<: *pibench-env
    ports:
      - "8000:8000"
    volumes:
      - filestore:/data
    depends_on:
      db:
        condition: service_healthy
      broker:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request, sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/api/v1/health', timeout=4).status != 200)"]
      interval: 10s
      timeout: 5s
      retries: 6
      start_period: 30s

  worker:
    build: *pibench-build
    image: pibench:0.1.0
    <<: *pibench-hardening
    # one PI at a time per container; scale with `--scale worker=N` (each replica gets its own hostname)
    command: ["celery", "-A", "app.jobs.celery_app", "worker", "--concurrency", "1", "--hostname", "worker@%h", "--loglevel", "INFO"]
    environment:
      <<: *pibench-env
    volumes:
      - filestore:/data
    depends_on:
      api:
        condition: service_healthy  # the schema is migrated once the api is up
      broker:
        condition: service_healthy
    healthcheck:
      test: ["CMD-SHELL", "celery -A app.jobs.celery_app inspect ping --timeout 10 -d worker@$$HOSTNAME"]
      interval: 30s
      timeout: 20s
      retries: 3
      start_period: 30s
    # a warm shutdown finishes the running PI; what does not finish is re-delivered (acks_late)
    stop_grace_period: 2m
    pids_limit: 512
    deploy:
      resources:
        limits:
          cpus: "1.0"
          memory: 3g

volumes:
  filestore:
  pgdata:
  brokerdata:
