"""The Celery application of the distributed job backend (``PIBENCH_JOB_BACKEND=celery``).

Workers: ``celery -A app.jobs.celery_app worker --concurrency 1`` on any machine that reaches the
broker, the database and the file store. Celery only carries job ids; the database is the source
of truth for job state (see :mod:`app.jobs.celery_backend`).

Settings (environment, prefix ``PIBENCH_CELERY_``, beside the service's ``PIBENCH_*``):
``BROKER_URL`` (Redis), ``QUEUE``, ``MAX_RETRIES``, ``RETRY_BACKOFF_MAX`` (s).
Time limits derive from ``PIBENCH_JOB_TIMEOUT`` (s): the runner enforces the timeout on the PI
program itself; the Celery soft/hard limits are a backstop 30/60 s later.
"""

from __future__ import annotations

from celery import Celery
from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from app.core.config import Settings, get_settings

#: seconds past ``job_timeout`` after which Celery interrupts (soft) / kills (hard) a task
SOFT_LIMIT_MARGIN = 30.0
HARD_LIMIT_MARGIN = 60.0


class CelerySettings(BaseSettings):
    """Broker-side knobs; every field maps to ``PIBENCH_CELERY_<FIELD>``."""

    model_config = SettingsConfigDict(env_prefix="PIBENCH_CELERY_", env_file=".env", extra="ignore")

    broker_url: str = "redis://127.0.0.1:6379/0"
    queue: str = "pibench-pi"
    #: retries of a task that hit a transient error (database or broker unreachable)
    max_retries: int = Field(5, ge=0)
    #: cap of the exponential retry backoff, s
    retry_backoff_max: int = Field(60, ge=1)


def celery_config(settings: Settings, celery_settings: CelerySettings) -> dict:
    """The Celery configuration: late acks, one message at a time, JSON only, time limits."""
    hard_limit = settings.job_timeout + HARD_LIMIT_MARGIN
    return {
        "broker_url": celery_settings.broker_url,
        "broker_connection_retry_on_startup": True,
        # a message stays in the broker until its task returned: a worker killed mid-job loses
        # nothing
        "task_acks_late": True,
        "task_reject_on_worker_lost": True,
        "worker_prefetch_multiplier": 1,
        # Redis re-delivers an unacknowledged message after this; longer than any task may run
        "broker_transport_options": {"visibility_timeout": 2 * hard_limit},
        "task_soft_time_limit": settings.job_timeout + SOFT_LIMIT_MARGIN,
        "task_time_limit": hard_limit,
        "task_default_queue": celery_settings.queue,
        "task_serializer": "json",
        "accept_content": ["json"],
        "task_ignore_result": True,  # results go to the database, not to a Celery backend
        "worker_send_task_events": False,
    }


def make_celery(
    settings: Settings | None = None, celery_settings: CelerySettings | None = None
) -> Celery:
    """A Celery app configured from the environment (or the given settings), tasks registered."""
    settings = settings or get_settings()
    celery_settings = celery_settings or CelerySettings()
    app = Celery("pibench")
    app.conf.update(celery_config(settings, celery_settings))
    app.pibench_settings = settings  # read by the tasks and the sweeper of app.jobs.celery_backend
    app.pibench_celery_settings = celery_settings
    from app.jobs import celery_backend  # the backend module imports this one

    celery_backend.register(app)
    return app



def __getattr__(name: str) -> Celery:
    """``celery -A app.jobs.celery_app`` looks up the module's ``app``: it is made from the
    environment on that first access, not when the module is imported (``celery_app`` is the same
    app).
    """
    if name not in ("app", "celery_app"):
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    app = make_celery()
    globals().update(app=app, celery_app=app)
    return app
