"""A run computed chunk by chunk (``pipeline.compute_run_streamed``, what ``pibench compute`` does)
gives the values of the whole run computed at once, bit for bit; the block-wise CSV reader (polars
or numpy, tables stored on disk) reads the same values and names bad cells at their line.
"""

from __future__ import annotations

import shutil
from importlib import util

import numpy as np
import pytest
from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import csv_reader
from pi_algorithms.ingest.csv_reader import StoredTable, read_table
from pi_algorithms.model import RobotModel
from pi_algorithms.pipeline import KEPT_COLUMNS, compute_run, compute_run_streamed

TRIAL = STS_EXPERIMENT / "498_125"


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel.from_config(REEMC_ROBOT_YAML)


class Chunks:
    """A table writer that keeps the chunks it is given (to compare them with the whole run)."""

    def __init__(self) -> None:
        self.chunks: list[dict[str, np.ndarray]] = []
        self.closed = False

    def write(self, table):
        self.chunks.append(dict(table))

    def close(self):
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def table(self) -> dict[str, np.ndarray]:
        return {name: np.concatenate([c[name] for c in self.chunks]) for name in self.chunks[0]}


@pytest.fixture(scope="module")
def awkward_trial(tmp_path_factory):
    """Trial 498_125 with what looks across frames: F/T stamps half a step late (interpolated
    across chunk ends), acc.csv's base columns zero (the base acceleration is derived from the
    whole run's base velocity), the chair on its own clock (aligned by the whole run's feet).
    """
    folder = tmp_path_factory.mktemp("awkward")
    for path in TRIAL.iterdir():
        shutil.copy(path, folder / path.name)
    for name in ("ftl", "ftr"):
        table = read_table(TRIAL / f"{name}.csv")
        values = table.values.copy()
        values[:, 0] += 0.5 * np.median(np.diff(values[:, 0]))
        body = "\n".join(";".join(f"{x:.17g}" for x in row) for row in values)
        (folder / f"{name}.csv").write_text(";".join(table.columns) + "\n" + body + "\n")
    acc = read_table(TRIAL / "acc.csv")
    values = acc.values.copy()
    values[:, 1:7] = 0.0
    body = "\n".join(";".join(f"{x:.17g}" for x in row) for row in values)
    (folder / "acc.csv").write_text(";".join(acc.columns) + "\n" + body + "\n")
    return folder


@pytest.mark.parametrize("chunk_frames", [50, 883])
def test_streamed_run_equals_the_whole_run(robot, awkward_trial, monkeypatch, chunk_frames):
    whole = compute_run(robot, awkward_trial, phases={"rise": (5.0, 9.0)})
    assert whole.quantities.base_acc_differentiated and whole.run.chair_fit is not None
    monkeypatch.setattr(csv_reader, "BLOCK_BYTES", 1 << 16)  # tables stored on disk in blocks
    writer = Chunks()
    streamed = compute_run_streamed(robot, awkward_trial, lambda: writer,
                                    phases={"rise": (5.0, 9.0)}, chunk_frames=chunk_frames)
    assert writer.closed and len(writer.chunks) == -(-whole.n_frames // chunk_frames)
    table = writer.table()
    assert list(table) == list(whole.table)
    for name, values in whole.table.items():
        np.testing.assert_array_equal(table[name], values, err_msg=name)
    assert set(streamed.table) == {c for c in KEPT_COLUMNS if c in whole.table}
    for name, values in streamed.table.items():
        np.testing.assert_array_equal(values, whole.table[name], err_msg=name)
    assert streamed.pis == whole.pis
    assert streamed.n_frames == whole.n_frames == 883


def test_streamed_run_cropped_to_the_common_span(robot, awkward_trial, tmp_path, monkeypatch):
    """The clock cut at its start (ftl.csv begins 30 rows late): the chunks start at that row."""
    for path in awkward_trial.iterdir():
        shutil.copy(path, tmp_path / path.name)
    lines = (awkward_trial / "ftl.csv").read_text().splitlines()
    (tmp_path / "ftl.csv").write_text("\n".join([lines[0], *lines[31:]]) + "\n")
    whole = compute_run(robot, tmp_path, crop_to_common=True)
    assert whole.n_frames < 883 and "cropped" in whole.pis["computation_notes"]["value"]
    monkeypatch.setattr(csv_reader, "BLOCK_BYTES", 1 << 16)
    writer = Chunks()
    streamed = compute_run_streamed(robot, tmp_path, lambda: writer, crop_to_common=True,
                                    chunk_frames=64)
    for name, values in whole.table.items():
        np.testing.assert_array_equal(writer.table()[name], values, err_msg=name)
    assert streamed.pis == whole.pis


def test_stored_table_reads_back_the_values(tmp_path, monkeypatch):
    monkeypatch.setattr(csv_reader, "BLOCK_BYTES", 1 << 14)
    table = read_table(TRIAL / "pos.csv")
    stored = read_table(TRIAL / "pos.csv", store_dir=tmp_path)
    assert isinstance(stored, StoredTable) and stored.n_rows == table.n_rows == 883
    np.testing.assert_array_equal(stored.time, table.time)
    np.testing.assert_array_equal(stored.block(100, 700).values, table.values[100:700])


def test_a_bad_cell_in_a_later_block_is_named_at_its_line(tmp_path, monkeypatch):
    monkeypatch.setattr(csv_reader, "BLOCK_BYTES", 1 << 14)
    lines = (TRIAL / "vel.csv").read_text().splitlines()
    cells = lines[700].split(";")
    cells[5] = "0.1x"
    lines[700] = ";".join(cells)
    path = tmp_path / "vel.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as err:
        read_table(path, store_dir=tmp_path)
    assert (err.value.row, err.value.column) == (701, lines[0].split(";")[5])
    assert "0.1x" in err.value.message


@pytest.mark.skipif(util.find_spec("polars") is None, reason="polars (the fastcsv extra) absent")
def test_polars_values_equal_numpy_values(monkeypatch):
    """Both parsers round correctly: the same float64 bits on real trial files."""
    for limit in ("POLARS_MIN_BYTES", "POLARS_LOADED_MIN_BYTES"):
        monkeypatch.setattr(csv_reader, limit, 1 << 40)
    numpy_tables = {name: read_table(TRIAL / f"{name}.csv") for name in ("pos", "ftl", "trq")}
    for limit in ("POLARS_MIN_BYTES", "POLARS_LOADED_MIN_BYTES"):
        monkeypatch.setattr(csv_reader, limit, 0)
    for name, expected in numpy_tables.items():
        np.testing.assert_array_equal(read_table(TRIAL / f"{name}.csv").values, expected.values)


@pytest.mark.skipif(util.find_spec("polars") is None, reason="polars (the fastcsv extra) absent")
@pytest.mark.parametrize("cell", ["0.1x", "nan", ""])
def test_a_bad_cell_is_named_when_polars_reads_the_whole_file(tmp_path, monkeypatch, cell):
    """A file of one block goes to polars from the file itself; a cell it refuses ("0.1x") or
    reads as a non-finite or missing number sends the file through the text path, which names it.
    """
    for limit in ("POLARS_MIN_BYTES", "POLARS_LOADED_MIN_BYTES"):
        monkeypatch.setattr(csv_reader, limit, 0)
    lines = (TRIAL / "vel.csv").read_text().splitlines()
    cells = lines[700].split(";")
    cells[5] = cell
    lines[700] = ";".join(cells)
    path = tmp_path / "vel.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as err:
        read_table(path)
    assert (err.value.row, err.value.column) == (701, lines[0].split(";")[5])
