"""PI manager: database job queue with leases, runners (local subprocess, docker), workers.

- ``queue.JobQueue``: claim (``FOR UPDATE SKIP LOCKED`` on PostgreSQL), heartbeat, finish, sweep.
- ``backend.JobBackend``: how workers learn about jobs (embedded threads by default; Celery in
  ``celery_backend``); the database stays the source of truth for job state.
- ``runners``: run one PI program on one run's files; ``executor`` glues inputs, runner, outputs.
"""
