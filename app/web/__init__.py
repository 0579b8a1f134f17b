"""Web front end: server-rendered pages on top of the REST API (see docs/web.md)."""
