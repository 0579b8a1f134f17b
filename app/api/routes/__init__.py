"""Route modules; ``api_router`` collects them under /api/v1."""

from __future__ import annotations

from fastapi import APIRouter

from app.api.routes import accounts, compare, experiments, health, jobs, protocols, robots, runs

api_router = APIRouter(prefix="/api/v1")
for module in (health, accounts, robots, protocols, experiments, runs, jobs, compare):
    api_router.include_router(module.router)
