"""pibench service: FastAPI API, SQL metadata, content-addressed file store and the PI manager."""
