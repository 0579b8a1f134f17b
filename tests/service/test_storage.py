"""The content-addressed file store, client file names and upload expansion (zip)."""

from __future__ import annotations

import hashlib
import io
import zipfile

import pytest

from app.core.errors import Invalid, TooLarge
from app.storage.filestore import FileStore
from app.storage.names import media_type, safe_name
from app.storage.uploads import store_uploads


@pytest.fixture
def store(tmp_path) -> FileStore:
    return FileStore(tmp_path / "store")


def test_put_is_content_addressed_and_deduplicated(store):
    data = b"time;x\n0;1\n" * 1000
    blob = store.put(io.BytesIO(data), limit=len(data))
    assert blob.sha256 == hashlib.sha256(data).hexdigest() and blob.size == len(data)
    assert blob.key == f"objects/{blob.sha256[:2]}/{blob.sha256}"
    assert store.read_bytes(blob.key) == data
    assert store.put(io.BytesIO(data), limit=len(data)) == blob
    assert len(list((store.root / "objects").rglob("*"))) == 2  # one folder, one blob


def test_put_over_limit_keeps_nothing(store):
    with pytest.raises(TooLarge, match="exceeds the upload limit of 1000 bytes"):
        store.put(io.BytesIO(b"x" * 1001), limit=1000, name="pos.csv")
    assert not list((store.root / "objects").iterdir())
    assert not list((store.root / "tmp").iterdir())
    assert store.put(io.BytesIO(b"x" * 1000), limit=1000).size == 1000


@pytest.mark.parametrize("name", ["../pos.csv", "/etc/passwd", "a/b.csv", "a\\b.csv", "..", ".",
                                  ".hidden", "", None, "x" * 200, "pos.csv\x00.txt", "C:pos.csv"])
def test_unsafe_names_are_refused(name):
    with pytest.raises(Invalid, match="not allowed"):
        safe_name(name)


@pytest.mark.parametrize("name", ["pos.csv", "chair_z_pre.csv", "reemc-identified.v2.urdf", "A1"])
def test_plain_names_pass(name):
    assert safe_name(name) == name


def test_media_types():
    assert [
        media_type(n) for n in ("pos.csv", "robot.yaml", "r.urdf", "x.zip", "mesh.STL", "x")
    ] == [
        "text/csv",
        "application/yaml",
        "application/xml",
        "application/zip",
        "model/stl",
        "application/octet-stream",
    ]


def _zip(members: dict[str, bytes], compression=zipfile.ZIP_STORED) -> io.BytesIO:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression) as z:
        for name, data in members.items():
            z.writestr(name, data)
    buf.seek(0)
    return buf


def test_zip_members_become_plain_named_blobs(store):
    archive = _zip({"trial/pos.csv": b"p", "trial/vel.csv": b"v", "__MACOSX/._pos.csv": b"junk",
                    "trial/.DS_Store": b"junk", "trial/": b""})
    items = store_uploads(store, [("trial.zip", archive), ("acc.csv", io.BytesIO(b"a"))],
                          max_file_bytes=100, max_files=10)
    assert [(i.name, store.read_bytes(i.blob.key)) for i in items] == [
        ("pos.csv", b"p"), ("vel.csv", b"v"), ("acc.csv", b"a")]


@pytest.mark.parametrize("members, error", [
    ({"../pos.csv": b"x"}, Invalid), ({"/abs/pos.csv": b"x"}, Invalid),
    ({"a/pos.csv": b"x", "b/pos.csv": b"y"}, Invalid), ({"pos.csv": b"0" * 101}, TooLarge),
    ({}, Invalid), ({"bad name!.csv": b"x"}, Invalid)])
def test_bad_zips(store, members, error):
    with pytest.raises(error):
        store_uploads(store, [("run.zip", _zip(members, zipfile.ZIP_DEFLATED))], 100, 10)


def test_not_a_zip_and_too_many_files(store):
    with pytest.raises(Invalid, match="not a valid zip"):
        store_uploads(store, [("run.zip", io.BytesIO(b"PK nothing"))], 100, 10)
    with pytest.raises(TooLarge, match="too many files"):
        store_uploads(store, [(f"f{i}.csv", io.BytesIO(b"x")) for i in range(3)], 100, 2)
