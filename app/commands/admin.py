"""``pibench admin``: labs, users, API tokens and the audit log, straight on the database.

Acts as the local admin (the one the first start made; recorded in the audit log as ``via: cli``).
Uses the same settings as ``pibench serve`` (``PIBENCH_DATABASE_URL``, ``--data-dir``).
"""

from __future__ import annotations

import argparse
import json
import secrets
import sys
from pathlib import Path

HELP = "manage labs, users and API tokens; read the audit log"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench admin`` (data dir) and its ``lab``, ``user`` and ``token`` verbs."""
    parser.add_argument(
        "--data-dir",
        type=Path,
        default=None,
        help="data dir of the service (default: $PIBENCH_DATA_DIR or ./pibench-data)",
    )
    sub = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    lab = sub.add_parser("lab", help="create or list labs").add_subparsers(
        dest="verb", required=True
    )
    lab.add_parser("create", help="a new lab").add_argument("name")
    lab.add_parser("list", help="every lab")
    user = sub.add_parser("user", help="create or list users").add_subparsers(
        dest="verb", required=True
    )
    create = user.add_parser("create", help="a new user (prints a generated password unless given)")
    create.add_argument("name")
    create.add_argument("--lab", required=True, help="the user's lab (by name)")
    create.add_argument("--admin", action="store_true", help="an admin: moderates every lab")
    create.add_argument("--password-file", type=Path, help="read the password from this file")
    user.add_parser("list", help="every user")
    token = sub.add_parser("token", help="create or revoke API tokens").add_subparsers(
        dest="verb", required=True
    )
    make = token.add_parser("create", help="a new token of a user (printed once)")
    make.add_argument("user")
    make.add_argument("--scope", choices=("read", "write", "admin"), default="write")
    make.add_argument("--name", default="cli")
    token.add_parser("revoke", help="revoke a token by id").add_argument("id", type=int)
    audit = sub.add_parser("audit", help="the newest audit events, one JSON object a line")
    audit.add_argument("--limit", type=int, default=50)


def main(args: argparse.Namespace) -> int:
    """Run one ``pibench admin`` verb on the service's database; 0 on success, 1 with the error on
    stderr.
    """
    from app.core.config import Settings
    from app.core.errors import ServiceError
    from app.runtime import Runtime

    runtime = Runtime.create(
        Settings(**({"data_dir": args.data_dir} if args.data_dir else {})), workers=0
    )
    try:
        with runtime.sessions() as session:
            for line in run(session, runtime, args):
                print(line)
        return 0
    except ServiceError as exc:
        print(f"pibench admin: {exc.message}", file=sys.stderr)
        return 1
    finally:
        runtime.close()


def run(session, runtime, args) -> list[str]:
    """The action's output lines."""
    from sqlalchemy import select

    from app.db.models import Lab, User
    from app.services import accounts, audit
    from app.services.access import Principal

    admin = runtime.local_admin
    actor = Principal(
        via="cli", scope="admin", user_id=admin.user_id, lab_id=admin.lab_id, name="cli"
    )
    if args.action == "lab" and args.verb == "create":
        lab = accounts.create_lab(session, actor, args.name)
        return [f"lab {lab.id} {lab.name}"]
    if args.action == "lab":
        return [f"{lab.id}\t{lab.name}" for lab in session.scalars(select(Lab).order_by(Lab.id))]
    if args.action == "user" and args.verb == "create":
        generated = args.password_file is None
        password = (
            secrets.token_urlsafe(16) if generated else args.password_file.read_text().strip()
        )
        lab = accounts.lab_by_name(session, args.lab)
        user = accounts.create_user(session, actor, lab.id, args.name,
                                    "admin" if args.admin else "member", password)
        return [f"user {user.id} {user.name} ({user.role}) in lab {lab.name}"] + (
            [f"password: {password}"] if generated else [])
    if args.action == "user":
        return [
            f"{u.id}\t{u.name}\t{u.role}\t{u.lab.name}"
            for u in session.scalars(select(User).order_by(User.id))
        ]
    if args.action == "token" and args.verb == "create":
        user = accounts.user_by_name(session, args.user)
        new = accounts.create_token(session, actor, user, args.scope, args.name)
        return [f"token {new.row.id} ({new.row.scope}) of {user.name}; shown once:", new.secret]
    if args.action == "token":
        row = accounts.revoke_token(session, actor, args.id)
        return [f"token {row.id} revoked at {row.revoked_at:%Y-%m-%d %H:%M:%S} UTC"]
    events = audit.list_events(session, args.limit, 0).items
    return [
        json.dumps(
            {
                "id": e.id,
                "at": e.at.isoformat(),
                "user_id": e.user_id,
                "lab_id": e.lab_id,
                "action": e.action,
                "target": f"{e.target_type}:{e.target_id}",
                **e.detail,
            }
        )
        for e in events
    ]
