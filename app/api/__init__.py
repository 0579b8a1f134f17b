"""HTTP layer: thin routes under /api/v1 that call app.services."""
