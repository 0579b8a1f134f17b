"""Alembic migrations on SQLite and PostgreSQL: 0002 (accounts) upgrades a database holding data
from before accounts (rows kept, without owner, published: as readable as before), downgrades to
0001 and upgrades again; the head schema equals the models (no pending autogenerate change).
"""

from __future__ import annotations

from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from sqlalchemy import create_engine, text

from app.db.base import Base
from app.db.migrate import alembic_config

NOW = "2026-01-01 00:00:00"


def _rows_before_accounts(engine) -> None:
    with engine.begin() as conn:
        conn.execute(
            text(
                "INSERT INTO protocols (id, title, definition, pi_programs, sha256, updated_at) "
                "VALUES ('p', 'P', '{}', '[]', 'x', :t)"
            ),
            {"t": NOW},
        )
        conn.execute(text("INSERT INTO robots (id, name, facts, config, created_at) "
                          "VALUES (1, 'old', '{}', '{}', :t)"), {"t": NOW})
        conn.execute(
            text(
                "INSERT INTO experiments (id, name, protocol_id, robot_id, metadata, created_at) "
                "VALUES (1, 'old', 'p', 1, '{}', :t)"
            ),
            {"t": NOW},
        )
        conn.execute(text("INSERT INTO runs (id, experiment_id, condition, created_at) "
                          "VALUES (1, 1, '{}', :t)"), {"t": NOW})


def test_accounts_migration_keeps_old_rows_readable(db_url):
    config = alembic_config(db_url)
    command.upgrade(config, "0001")
    engine = create_engine(db_url)
    try:
        _rows_before_accounts(engine)
        command.upgrade(config, "0002")
        with engine.connect() as conn:
            robot = conn.execute(text("SELECT lab_id, published FROM robots")).one()
            experiment = conn.execute(text("SELECT lab_id, published FROM experiments")).one()
            run = conn.execute(text("SELECT lab_id, retracted_at FROM runs")).one()
            assert tuple(robot) == tuple(experiment) == (None, True) and tuple(run) == (None, None)
            for table in ("labs", "users", "api_tokens", "web_sessions", "audit_events"):
                assert conn.execute(text(f"SELECT count(*) FROM {table}")).scalar() == 0
        command.downgrade(config, "0001")
        with engine.connect() as conn:
            assert conn.execute(text("SELECT count(*) FROM runs")).scalar() == 1
        command.upgrade(config, "head")
        with engine.connect() as conn:
            assert compare_metadata(MigrationContext.configure(conn), Base.metadata) == []
    finally:
        engine.dispose()
