"""Content-addressed blob store: ``<root>/objects/<aa>/<sha256>``; writes are streamed and atomic.

Uploads go to a request's scratch folder first (``FileStore.scratch``, below ``<root>/tmp``): a
rejected request leaves nothing behind, and only the blobs of an accepted one are promoted into
``objects/``. Scratch folders are locked by their process (``app.storage.workdir``); the ones of a
killed process are swept by ``FileStore.sweep`` (at start and with every new scratch folder).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from app.core.errors import TooLarge
from app.storage.workdir import locked_dir, remove_orphans

CHUNK = 1024 * 1024
#: a temp file of a direct ``put`` (job outputs, samples) older than this is a killed writer's (s)
LOOSE_TEMP_SECONDS = 3600.0


@dataclass(frozen=True)
class Blob:
    """A stored file: content sha256, size (bytes) and storage key (relative to the store root)."""
    sha256: str
    size: int  # bytes
    key: str  # storage key, relative to the store root


class FileStore:
    """Blobs named by their sha256; identical content is stored once."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        (self.root / "tmp").mkdir(parents=True, exist_ok=True)
        (self.root / "objects").mkdir(parents=True, exist_ok=True)

    def put(self, source: IO[bytes], limit: int, name: str = "upload") -> Blob:
        """Stream ``source`` into the store; ``TooLarge`` (nothing kept) beyond ``limit`` bytes."""
        return self._write(
            source, limit, name, lambda sha: f"objects/{sha[:2]}/{sha}", self.root / "tmp"
        )

    def _write(self, source: IO[bytes], limit: int, name: str, key_of, tmp_dir: Path) -> Blob:
        """Stream ``source`` to a temp file in ``tmp_dir``, then move it to ``key_of(sha256)``."""
        digest = hashlib.sha256()
        size = 0
        fd, tmp = tempfile.mkstemp(dir=tmp_dir)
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
            key = key_of(sha)
            dest = self.root / key
            dest.parent.mkdir(exist_ok=True)
            os.replace(tmp, dest)
            return Blob(sha, size, key)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    @contextmanager
    def scratch(self) -> Iterator[Scratch]:
        """A request's private folder in the store, removed on exit (see the module docstring)."""
        self.sweep()
        with locked_dir(self.root / "tmp", "req") as path:
            yield Scratch(self, path)

    def sweep(self) -> list[Path]:
        """Remove what killed processes left in ``tmp/``: unlocked scratch folders, and temp files
        of direct writes older than ``LOOSE_TEMP_SECONDS``. Returns the removed paths.
        """
        tmp = self.root / "tmp"
        removed = remove_orphans(tmp, "req-*")
        for path in tmp.glob("tmp*"):
            try:
                if path.is_file() and time.time() - path.stat().st_mtime > LOOSE_TEMP_SECONDS:
                    path.unlink()
                    removed.append(path)
            except FileNotFoundError:
                continue
        return removed

    def path(self, key: str) -> Path:
        """Filesystem path of a stored blob (keys come from the store, never from clients)."""
        return self.root / key

    def read_bytes(self, key: str) -> bytes:
        """Content of the blob ``key``."""
        return self.path(key).read_bytes()

    def copy_to(self, key: str, dest: Path) -> None:
        """Copy the blob ``key`` to the file ``dest``."""
        shutil.copyfile(self.path(key), dest)

    def materialize(self, files: Iterable[tuple[str, str]], dest: Path) -> list[Path]:
        """Copy ``(name, storage_key)`` blobs into ``dest`` under their (validated) names."""
        dest.mkdir(parents=True, exist_ok=True)
        paths = []
        for name, key in files:
            path = dest / name
            self.copy_to(key, path)
            paths.append(path)
        return paths


class Scratch:
    """Uploads of one request: blobs kept in ``<folder>/blobs`` until ``promote`` moves them into
    the store; ``folder(name)`` gives a subfolder for files copied out for validation.
    """

    def __init__(self, store: FileStore, path: Path) -> None:
        self.store, self.path = store, path
        self.prefix = path.relative_to(store.root).as_posix()

    def put(self, source: IO[bytes], limit: int, name: str = "upload") -> Blob:
        """Like ``FileStore.put``, into the scratch folder (readable through the store by its
        key).
        """
        (self.path / "blobs").mkdir(exist_ok=True)
        return self.store._write(
            source, limit, name, lambda sha: f"{self.prefix}/blobs/{sha}", self.path
        )

    def promote(self, blob: Blob) -> Blob:
        """The blob moved into the store's ``objects/`` (kept once when the store has it
        already).
        """
        key = f"objects/{blob.sha256[:2]}/{blob.sha256}"
        source = self.store.path(blob.key)
        if source.exists():
            dest = self.store.path(key)
            dest.parent.mkdir(exist_ok=True)
            os.replace(source, dest)
        return Blob(blob.sha256, blob.size, key)

    def folder(self, name: str) -> Path:
        """The work folder ``name`` under the store's temporary root."""
        return self.path / name
