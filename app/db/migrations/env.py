"""Alembic environment: online migrations only; PostgreSQL serialises concurrent upgrades; SQLite
migrates with foreign keys off (batch mode rebuilds tables that others reference).
"""

from __future__ import annotations

from alembic import context
from sqlalchemy import text

from app.db import models  # noqa: F401  (registers the tables)
from app.db.base import Base
from app.db.session import make_engine

#: arbitrary key of the advisory lock held while migrating on PostgreSQL
_LOCK_KEY = 774_211_505


def run_migrations_online() -> None:
    """Apply the migrations on a connection to the configured database (Alembic's online mode)."""
    url = context.config.get_main_option("sqlalchemy.url")
    if url is None:
        raise RuntimeError("alembic config has no sqlalchemy.url (app.db.migrate.alembic_config)")
    engine = make_engine(url)
    with engine.connect() as conn:
        postgres = conn.dialect.name == "postgresql"
        if postgres:
            conn.execute(text("SELECT pg_advisory_lock(:k)"), {"k": _LOCK_KEY})
            conn.commit()
        sqlite = conn.dialect.name == "sqlite"
        # batch migrations copy tables: other tables' foreign keys must not fire meanwhile
        if sqlite:
            conn.exec_driver_sql("PRAGMA foreign_keys=OFF")
            conn.commit()
        try:
            context.configure(
                connection=conn, target_metadata=Base.metadata, render_as_batch=sqlite
            )
            with context.begin_transaction():
                context.run_migrations()
        finally:
            if sqlite:
                conn.exec_driver_sql("PRAGMA foreign_keys=ON")
                conn.commit()
            if postgres:
                conn.execute(text("SELECT pg_advisory_unlock(:k)"), {"k": _LOCK_KEY})
                conn.commit()
    engine.dispose()


run_migrations_online()
