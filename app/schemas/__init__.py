"""Pydantic response/request models of the API."""
