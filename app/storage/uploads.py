"""Expand a request's uploaded files (plain files or one zip) into named blobs in the store."""

from __future__ import annotations

import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import PurePosixPath
from typing import IO

from app.core.errors import Invalid, TooLarge
from app.storage.filestore import Blob, FileStore, Scratch
from app.storage.names import safe_name


@dataclass(frozen=True)
class NamedBlob:
    """An uploaded file as stored: the client's file name and the blob."""
    name: str
    blob: Blob


def _zip_member_name(info: zipfile.ZipInfo, archive: str) -> str | None:
    """Plain file name of a zip member (folders inside the zip are dropped); None to skip it."""
    path = PurePosixPath(info.filename.replace("\\", "/"))
    if info.is_dir() or path.name.startswith(".") or "__MACOSX" in path.parts:
        return None
    if path.is_absolute() or ".." in path.parts:
        raise Invalid(f"zip member {info.filename!r} has an unsafe path", file=archive)
    return safe_name(path.name, field=archive)


class _Budget:
    """Files and bytes stored so far for one request (zip members included)."""

    def __init__(self, max_files: int, max_bytes: int, field: str) -> None:
        self.max_files, self.max_bytes, self.field = max_files, max_bytes, field
        self.files = self.bytes = 0

    def add(self, blob: Blob) -> Blob:
        self.files += 1
        self.bytes += blob.size
        if self.files > self.max_files:
            raise TooLarge(
                f"too many files (more than {self.max_files})",
                field=self.field,
                limit=self.max_files,
            )
        if self.bytes > self.max_bytes:
            raise TooLarge(
                f"the files of this request exceed the limit of {self.max_bytes} bytes in all "
                "(zip members included)",
                field=self.field,
                limit=self.max_bytes,
            )
        return blob


def store_uploads(store: FileStore | Scratch, uploads: Sequence[tuple[str | None, IO[bytes]]],
                  max_file_bytes: int, max_files: int, field: str = "files",
                  max_total_bytes: int | None = None) -> list[NamedBlob]:
    """Store each upload; a ``*.zip`` upload is expanded into its members. Names must be unique;
    at most ``max_files`` files of ``max_total_bytes`` in all (zip members counted as stored).
    """
    budget = _Budget(max_files, max_total_bytes or max_files * max_file_bytes, field)
    out: list[NamedBlob] = []
    for client_name, fileobj in uploads:
        name = safe_name(client_name, field)
        if name.lower().endswith(".zip"):
            out.extend(_expand_zip(store, name, fileobj, max_file_bytes, budget))
        else:
            out.append(NamedBlob(name, budget.add(store.put(fileobj, max_file_bytes, name))))
    seen: set[str] = set()
    for item in out:
        if item.name in seen:
            raise Invalid(f"file {item.name!r} given twice", field=field, file=item.name)
        seen.add(item.name)
    return out


def _expand_zip(store: FileStore | Scratch, name: str, fileobj: IO[bytes], max_file_bytes: int,
                budget: _Budget) -> list[NamedBlob]:
    try:
        archive = zipfile.ZipFile(fileobj)
    except zipfile.BadZipFile as exc:
        raise Invalid(f"{name} is not a valid zip archive: {exc}", file=name) from None
    members = []
    with archive:
        for info in archive.infolist():
            member = _zip_member_name(info, name)
            if member is None:
                continue
            try:
                with archive.open(info) as src:  # size checked while streaming: no zip bombs
                    members.append(
                        NamedBlob(member, budget.add(store.put(src, max_file_bytes, member)))
                    )
            except (zipfile.BadZipFile, RuntimeError, NotImplementedError) as exc:
                raise Invalid(
                    f"cannot read {info.filename!r} from {name}: {exc}", file=name
                ) from None
    if not members:
        raise Invalid(f"{name} contains no files", file=name)
    return members
