"""Content-addressed blob store: ``<root>/objects/<aa>/<sha256>``; writes are streamed and atomic."""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from app.core.errors import TooLarge

CHUNK = 1024 * 1024


@dataclass(frozen=True)
class Blob:
    sha256: str
    size: int  # bytes
    key: str  # storage key, relative to the store root


class FileStore:
    """Blobs named by their sha256; identical content is stored once."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        (self.root / "tmp").mkdir(parents=True, exist_ok=True)
        (self.root / "objects").mkdir(parents=True, exist_ok=True)

    def put(self, source: BinaryIO, limit: int, name: str = "upload") -> Blob:
        """Stream ``source`` into the store; ``TooLarge`` (nothing kept) beyond ``limit`` bytes."""
        digest = hashlib.sha256()
        size = 0
        fd, tmp = tempfile.mkstemp(dir=self.root / "tmp")
        try:
            with os.fdopen(fd, "wb") as out:
                while chunk := source.read(CHUNK):
                    size += len(chunk)
                    if size > limit:
                        raise TooLarge(f"{name} exceeds the upload limit of {limit} bytes",
                                       file=name, limit=limit)
                    digest.update(chunk)
                    out.write(chunk)
            sha = digest.hexdigest()
            key = f"objects/{sha[:2]}/{sha}"
            dest = self.root / key
            dest.parent.mkdir(exist_ok=True)
            os.replace(tmp, dest)
            return Blob(sha, size, key)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def put_bytes(self, data: bytes, name: str = "data") -> Blob:
        import io

        return self.put(io.BytesIO(data), limit=len(data), name=name)

    def path(self, key: str) -> Path:
        """Filesystem path of a stored blob (keys come from the store, never from clients)."""
        return self.root / key

    def read_bytes(self, key: str) -> bytes:
        return self.path(key).read_bytes()

    def copy_to(self, key: str, dest: Path) -> None:
        shutil.copyfile(self.path(key), dest)
