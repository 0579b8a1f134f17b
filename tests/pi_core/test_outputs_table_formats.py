"""The per-frame table's fast writers: vectorised float text (against Python's own float parsing
and ``repr``), metrics.csv and metrics.parquet holding the same values, the plot's reductions.
"""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
import pytest
from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT

from pi_algorithms.cli import main
from pi_algorithms.outputs import METRICS_COLUMNS, open_table_writer, read_metrics_csv
from pi_algorithms.outputs.float_text import ABSOLUTE_ERROR, LIMIT, BlockFormatter, format_block
from pi_algorithms.outputs.run_plot import envelope, thin_trajectory


def _parsed(text: bytes) -> np.ndarray:
    return np.array([[float(v) for v in line.split(",")] for line in text.decode().splitlines()])


def test_float_text_of_special_and_short_values():
    values = np.array(
        [
            [0.0, -0.0, 1.0, -3.25, 0.5, 2.5e12, 1e-5, 1e100, 1e-310, 999.9999999996, -4e-10],
            [np.nan, np.inf, -np.inf, 123456.789, 99999999999999.99, 7.0, -1e-100, 5e-324, 0.1,
             -1234.5678, 1e6],
        ]
    )
    assert format_block(values).decode().splitlines() == [
        "0,0,1,-3.25,0.5,2500000000000.0,0.00001,1e+100,0,1000,0",
        "nan,inf,-inf,123456.789,99999999999999.98,7,0,0,0.1,-1234.5678,1000000.0"]


def test_float_text_is_fixed_point_within_the_stated_error_for_any_double():
    rng = np.random.default_rng(7)
    values = np.concatenate([
        rng.normal(size=20_000) * 10.0 ** rng.integers(-12, 8, 20_000),
        np.frombuffer(rng.bytes(8 * 20_000), dtype=np.float64),  # every bit pattern, NaN/inf too
        np.round(rng.random(20_000), 6),
        10.0 ** np.arange(-307, 308)])
    text = format_block(values.reshape(-1, 5))
    back = _parsed(text).ravel()
    fixed = np.abs(values) < LIMIT
    np.testing.assert_array_equal(back[~fixed], values[~fixed])  # repr, nan, inf: exact
    assert np.all(np.abs(back[fixed] - values[fixed])
                  <= ABSOLUTE_ERROR + 2.0**-52 * np.abs(values[fixed]))
    # Python's correctly rounded 9 decimals (trailing zeros dropped), or one unit of the 9th off
    expected = [f"{v:.9f}".rstrip("0").rstrip(".") for v in values[fixed]]
    written = np.array(text.decode().replace("\n", ",").split(",")[:-1])[fixed]
    same = written == np.array([("0" if e == "-0" else e) for e in expected])
    assert same.mean() > 0.999
    off = np.abs(back[fixed][~same] - np.array(expected, dtype=float)[~same])
    assert np.all(off <= 1e-9 + 2.0**-51 * np.abs(values[fixed][~same]))
    np.testing.assert_array_equal(back[40_000:60_000], values[40_000:60_000])  # short decimals


def test_a_formatter_kept_from_block_to_block_writes_each_block_as_alone():
    """Its work arrays, kept from a larger block, hold nothing of it into a smaller one."""
    rng = np.random.default_rng(3)
    big = rng.normal(size=(300, 7)) * 1e4  # 2 groups of integer digits
    big[::7, 2] = np.nan
    blocks = [big, rng.normal(size=(40, 7)), np.zeros((3, 7)), rng.normal(size=(41, 3)) * 1e9,
              rng.normal(size=(5, 7))]
    formatter = BlockFormatter()
    for block in blocks:
        text = formatter(block)
        assert text == format_block(block)
        back = _parsed(text)
        assert back.shape == block.shape
        fixed = np.abs(block) < LIMIT
        assert np.all(np.abs(back[fixed] - block[fixed])
                      <= ABSOLUTE_ERROR + 2.0**-52 * np.abs(block[fixed]))
        np.testing.assert_array_equal(back[~fixed], block[~fixed])


def test_metrics_csv_and_parquet_hold_the_same_values(tmp_path):
    out_csv, out_parquet = tmp_path / "csv", tmp_path / "parquet"
    trial = STS_EXPERIMENT / "477_104"
    assert (
        main(["compute", "--no-plot", "--robot", str(REEMC_ROBOT_YAML), str(trial), str(out_csv)])
        == 0
    )
    assert main(["compute", "--no-plot", "--format", "parquet", "--robot", str(REEMC_ROBOT_YAML),
                 str(trial), str(out_parquet)]) == 0
    assert not (out_parquet / "metrics.csv").exists()
    csv = read_metrics_csv(out_csv / "metrics.csv")
    parquet = pq.read_table(out_parquet / "metrics.parquet").to_pandas()
    assert list(parquet.columns) == list(csv.columns) and list(
        csv.columns[: len(METRICS_COLUMNS)]
    ) == list(METRICS_COLUMNS)
    assert len(parquet) == len(csv) == 774
    for name in csv.columns:
        a, b = parquet[name].to_numpy(), csv[name].to_numpy()
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b), err_msg=name)
        ok = ~np.isnan(a)
        assert np.all(np.abs(a[ok] - b[ok]) <= ABSOLUTE_ERROR + 2.0**-52 * np.abs(a[ok])), name


@pytest.mark.parametrize("table_format", ["csv", "parquet"])
def test_streamed_table_equals_one_chunk_and_rejects_other_columns(tmp_path, table_format):
    rng = np.random.default_rng(3)
    table = {name: rng.normal(size=3000) for name in METRICS_COLUMNS}
    table["chair_force"] = np.where(rng.random(3000) < 0.1, np.nan, rng.normal(size=3000) * 300)
    with open_table_writer(tmp_path / "streamed", table_format) as writer:
        for start in range(0, 3000, 700):
            writer.write({k: v[start:start + 700] for k, v in table.items()})
        with pytest.raises(ValueError, match="differ"):
            writer.write({**{k: v[:2] for k, v in table.items()}, "extra": np.zeros(2)})
    assert writer.rows == 3000
    with open_table_writer(tmp_path / "whole", table_format) as writer:
        writer.write(table)
    name = writer.path.name
    if table_format == "csv":
        assert (tmp_path / "streamed" / name).read_bytes() == writer.path.read_bytes()
        return
    streamed = pq.read_table(tmp_path / "streamed" / name)
    assert streamed.num_rows == 3000 and streamed.column_names == list(table)
    for column, values in table.items():  # float64, exactly the values written
        np.testing.assert_array_equal(streamed[column].to_numpy(), values)


def test_envelope_keeps_every_bins_extremes():
    rng = np.random.default_rng(5)
    time = np.arange(100_000) * 0.005
    values = np.cumsum(rng.normal(size=time.size))
    values[30_000:30_500] = np.nan  # a gap: all-NaN bins stay NaN
    t, v = envelope(time, values, bins=1000)
    assert len(t) == len(v) == 2000 and np.all(np.diff(t) >= 0)
    assert np.nanmax(v) == np.nanmax(values) and np.nanmin(v) == np.nanmin(values)
    per_bin = values.reshape(1000, 100)
    np.testing.assert_array_equal(v[0::2], np.fmin.reduce(per_bin, axis=1))
    np.testing.assert_array_equal(v[1::2], np.fmax.reduce(per_bin, axis=1))
    assert np.isnan(v[600:610]).all()
    short = np.arange(10.0)
    assert envelope(short, short, bins=1000)[1] is short


def _cell_steps(x, y, grid, low, size):
    """The unordered pairs of different grid cells that consecutive finite points join."""
    cells = np.floor((np.column_stack([x, y]) - low) / size).astype(int)
    ok = np.isfinite(x) & np.isfinite(y)
    joined = ok[1:] & ok[:-1] & np.any(cells[1:] != cells[:-1], axis=1)
    ends = [tuple(map(tuple, pair)) for pair in zip(cells[:-1][joined], cells[1:][joined],
                                                     strict=True)]
    return {tuple(sorted(pair)) for pair in ends}


def test_thinned_trajectory_draws_every_step_between_cells_once():
    """Every step of the path between two grid cells is drawn between those cells' centres (within
    half a cell of the points), once: the path repeated 20 times thins to the path once.
    """
    angle = np.linspace(0, 2 * np.pi, 10_000)
    x, y = np.cos(angle) * 0.1, np.sin(angle) * 0.05 + 0.01 * np.sin(7 * angle)
    x[5000:5010] = np.nan  # a gap breaks the line
    grid = 500
    low = np.array([np.nanmin(x), np.nanmin(y)])
    size = (np.array([np.nanmax(x), np.nanmax(y)]) - low) / (grid - 1)
    tx, ty = thin_trajectory(x, y, grid=grid)
    assert len(tx) < len(x) / 4
    assert _cell_steps(tx, ty, grid, low, size) == _cell_steps(x, y, grid, low, size)
    finite = np.isfinite(tx)
    offsets = (np.column_stack([tx, ty])[finite] - low) / size % 1.0
    np.testing.assert_allclose(offsets, 0.5, atol=1e-6)  # cell centres
    repeated = thin_trajectory(np.tile(x, 20), np.tile(y, 20), grid=grid)
    np.testing.assert_array_equal(repeated[0], tx)
    np.testing.assert_array_equal(repeated[1], ty)


def test_a_resting_trajectory_stays_a_point():
    """A path that never leaves its cell is kept as that cell's centre."""
    x, y = np.full(5000, 0.3), np.full(5000, -0.1)
    tx, ty = thin_trajectory(x, y, grid=100)
    assert len(tx) == 1 and abs(tx[0] - 0.3) < 1e-8 and abs(ty[0] + 0.1) < 1e-8
