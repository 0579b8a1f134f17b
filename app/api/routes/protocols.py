"""``/api/v1/protocols``: the benchmark protocols the service knows and their leaderboards."""

from __future__ import annotations

from fastapi import APIRouter

from app.api.auth import ReaderDep
from app.api.deps import PageDep, SessionDep
from app.db.models import Experiment
from app.schemas.common import Page
from app.schemas.resources import ProtocolOut
from app.services import protocols as service
from app.services.access import visible
from app.services.summary import leaderboard

router = APIRouter(prefix="/protocols", tags=["protocols"])


@router.get("", response_model=Page[ProtocolOut])
def list_protocols(session: SessionDep, page: PageDep, _: ReaderDep):
    """The protocols the service knows, a page at a time."""
    result = service.list_protocols(session, page.limit, page.offset)
    return Page(items=[ProtocolOut.model_validate(p) for p in result.items], total=result.total,
                limit=result.limit, offset=result.offset)


@router.get("/{protocol_id}", response_model=ProtocolOut)
def get_protocol(protocol_id: str, session: SessionDep, _: ReaderDep):
    """One protocol: its PI programs and scoring."""
    return ProtocolOut.model_validate(service.get_protocol(session, protocol_id))


@router.get("/{protocol_id}/leaderboard")
def get_leaderboard(protocol_id: str, session: SessionDep, principal: ReaderDep) -> dict:
    """Robots ranked by protocol score (best experiment each), with the PIs of the scored level:
    over published experiments and the caller's lab's; retracted runs left out.
    """
    return leaderboard(session, protocol_id, visible(Experiment, principal))
