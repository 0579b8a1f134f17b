"""Reading the run upload form: repeatable ``files`` plus condition fields."""

from __future__ import annotations

from typing import Any, BinaryIO

from fastapi import Request
from starlette.datastructures import UploadFile

from app.core.config import Settings
from app.core.errors import Invalid
from app.services.runs import parse_condition_value

MAX_FIELDS = 100

RUN_FORM_OPENAPI = {
    "requestBody": {
        "required": True,
        "content": {
            "multipart/form-data": {
                "schema": {
                    "type": "object",
                    "required": ["files"],
                    "properties": {
                        "files": {
                            "type": "array",
                            "items": {"type": "string", "format": "binary"},
                            "description": "pos/vel/acc/trq/ftl/ftr/ext_wrench/chair*.csv (+ "
                            "condition.yaml), or one zip",
                        },
                        "chair_height_pct": {"type": "number"},
                        "foot_position_pct": {"type": "number"},
                        "repetition": {"type": "integer"},
                    },
                    "additionalProperties": {
                        "type": "string",
                        "description": "further condition fields",
                    },
                }
            }
        },
    }
}


async def read_run_form(request: Request, settings: Settings
                        ) -> tuple[list[tuple[str | None, BinaryIO]], dict[str, Any]]:
    """``(uploads, condition)``: files of field ``files``; every other field is a condition
    value.
    """
    if not request.headers.get("content-type", "").startswith("multipart/form-data"):
        raise Invalid("send the run as multipart/form-data with the files in the field 'files'",
                      field="files")
    form = await request.form(max_files=settings.max_files_per_request, max_fields=MAX_FIELDS)
    uploads: list[tuple[str | None, BinaryIO]] = []
    condition: dict[str, Any] = {}
    for key, value in form.multi_items():
        if key == "files":
            if not isinstance(value, UploadFile):
                raise Invalid("field 'files' must carry file uploads", field="files")
            uploads.append((value.filename, value.file))
        elif isinstance(value, UploadFile):
            raise Invalid(f"unexpected file in field {key!r}: files go in 'files'", field=key)
        else:
            condition[key] = parse_condition_value(value)
    return uploads, condition
