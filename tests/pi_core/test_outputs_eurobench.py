"""EUROBENCH PI YAML files and metrics.csv: round trips and validation errors."""

import math

import numpy as np
import pytest
import yaml

from pi_algorithms.errors import InputError
from pi_algorithms.outputs import (
    METRICS_COLUMNS,
    eurobench,
    matrix,
    read_metrics_csv,
    read_pi,
    scalar,
    string,
    validate_pi,
    vector,
    vector_of_matrix,
    vector_of_vector,
    write_metrics_csv,
    write_pi,
)

DOCS = {
    "scalar": scalar(np.float64(0.04), unit="m"),
    "vector": vector(np.array([1.0, np.nan, 3.0]), label=["a", "b", "c"], unit="N"),
    "matrix": matrix(
        np.arange(6.0).reshape(2, 3), row_label=["r1", "r2"], col_label=["x", "y", "z"]
    ),
    "vector_of_vector": vector_of_vector([(["t1", "t2"], [1.0, 2.0]), (None, np.array([3.0]))]),
    "vector_of_matrix": vector_of_matrix(
        [(["a"], ["b", "c"], [[1.0, 2.0]]), (None, None, [[5.0]])]
    ),
    "string": string("stood up"),
}


@pytest.mark.parametrize("kind", list(DOCS))
def test_round_trip(tmp_path, kind):
    path = write_pi(tmp_path, f"pi_{kind}", DOCS[kind])
    assert path == tmp_path / f"pi_{kind}.yaml"
    back = read_pi(path)
    assert back["type"] == kind
    assert yaml.safe_dump(back) == yaml.safe_dump(DOCS[kind])  # NaN != NaN, compare the text


@pytest.mark.skipif(not hasattr(yaml, "CSafeDumper"), reason="PyYAML built without libyaml")
def test_c_and_python_emitters_write_the_same_text():
    odd = [
        vector(
            [np.nan, -0.0, 1e-300, 123456789012345.0, -2.5e-7],
            label=["é ü", "a: b", "'q'", "#x", "-"],
            unit="N·m",
        ),
        string("two\nlines – μ = 0.7; x: y"),
        *DOCS.values(),
    ]
    assert eurobench._PiDumper.__mro__[1] is yaml.CSafeDumper  # the fast one is used
    def text(doc, base):
        return yaml.dump(doc, Dumper=eurobench.pi_dumper(base), sort_keys=False, allow_unicode=True,
                         width=1_000_000)

    for doc in odd:
        assert text(doc, yaml.CSafeDumper) == text(doc, yaml.SafeDumper)
    # flow style for leaf lists
    assert "value: [1.0, .nan, 3.0]\n" in text(DOCS["vector"], yaml.CSafeDumper)


def test_direct_yaml_text_reads_back_as_the_document():
    odd = [
        vector([np.nan, -0.0, 1e-300, 1e17, 123456789012345.0, -2.5e-7],
               label=["a", "b c", "yes", "1", "it's", "é ü"], unit="N·m"),
        vector([]),
        string("two\nlines – μ = 0.7; x: y # z"),  # left to PyYAML's emitter
        string("tab\there"), string("\u2028"), string("Null"), string(""), string("'quoted' - [x]"),
        *DOCS.values(),
    ]
    for doc in odd:
        text = eurobench.pi_yaml_text(doc)
        assert yaml.safe_dump(yaml.safe_load(text)) == yaml.safe_dump(doc), text
    assert eurobench.pi_yaml_text(DOCS["vector_of_matrix"]) == (
        "type: vector_of_matrix\nvalue:\n- row_label: [a]\n  col_label: [b, c]\n  value:\n"
        "  - [1.0, 2.0]\n- value:\n  - [5.0]\n")
    one = eurobench.pi_yaml_text(scalar(1e17, unit="1"))
    assert one == "type: scalar\nvalue: 1.0e+17\nunit: '1'\n"


def test_builders_give_plain_python_values_and_reference_keys(tmp_path):
    doc = DOCS["vector"]
    assert set(doc) == {"type", "value", "label", "unit"}
    assert all(type(v) is float for v in doc["value"])
    assert type(DOCS["scalar"]["value"]) is float
    assert set(DOCS["vector_of_vector"]) == {"type", "values"}
    assert DOCS["vector_of_vector"]["values"][0] == {"label": ["t1", "t2"], "value": [1.0, 2.0]}
    text = write_pi(tmp_path, "v", doc).read_text()
    assert ".nan" in text and "numpy" not in text
    assert math.isnan(read_pi(tmp_path / "v.yaml")["value"][1])


@pytest.mark.parametrize("name", ["Bad", "a-b", "", "../x", "a.yaml", "x" * 200])
def test_pi_name_validated(tmp_path, name):
    with pytest.raises(InputError, match="invalid PI name"):
        write_pi(tmp_path, name, DOCS["scalar"])


INVALID = [
    # (document, key named in the error, message fragment)
    ([1, 2], None, "mapping"),
    ({"type": "scalars", "value": 1.0}, "type", "must be one of"),
    ({"type": ["scalar"], "value": 1.0}, "type", "must be one of"),
    ({"type": "scalar"}, "value", "missing"),
    ({"type": "scalar", "value": "4"}, "value", "expected a number"),
    ({"type": "scalar", "value": True}, "value", "expected a number"),
    ({"type": "scalar", "value": np.float64(1.0)}, "value", "expected a number, got float64"),
    ({"type": "scalar", "value": float("inf")}, "value", "infinite"),
    ({"type": "scalar", "value": 1.0, "extra": 2}, "extra", "not allowed"),
    ({"type": "scalar", "value": 1.0, "unit": 3}, "unit", "expected a string"),
    ({"type": "vector", "value": [1.0, 2.0], "label": ["a"]}, "label", "1 labels for 2 values"),
    ({"type": "vector", "value": [1.0, None]}, "value[1]", "expected a number"),
    ({"type": "vector", "value": 1.0}, "value", "list of numbers"),
    ({"type": "vector", "values": [1.0]}, "values", "not allowed"),
    ({"type": "matrix", "value": [[1.0, 2.0], [3.0]]}, "value[1]", "row has 1 values"),
    ({"type": "matrix", "value": [[1.0]], "col_label": ["a", "b"]}, "col_label", "2 labels"),
    ({"type": "vector_of_vector", "value": []}, "value", "not allowed"),
    ({"type": "vector_of_vector", "values": [{"label": ["a"], "value": [1.0]},
                                             {"label": ["a"], "value": [1.0, 2.0]}]},
     "values[1].label", "1 labels for 2 values"),
    ({"type": "vector_of_vector", "values": [{"label": ["a"]}]}, "values[0].value", "missing"),
    ({"type": "vector_of_matrix", "value": [{"value": [[1.0]], "rows": []}]}, "value[0].rows",
     "not allowed"),
    ({"type": "string", "value": 5}, "value", "expected a string"),
    ({"type": "vector", "value": [1.0], "label": [{"a": 1}]}, "label[0]", "label must be"),
]


@pytest.mark.parametrize("doc, key, message", INVALID)
def test_validation_errors_name_the_key(doc, key, message):
    with pytest.raises(InputError, match=message) as err:
        validate_pi(doc, source="some_pi.yaml")
    assert err.value.key == key
    assert err.value.file == "some_pi.yaml"


def test_read_errors_name_file_and_row(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("type: vector\nvalue: [1.0, 2.0\n")
    with pytest.raises(InputError, match="invalid YAML") as err:
        read_pi(bad)
    assert err.value.file == bad and err.value.row is not None
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("type: vector\nvalue: [1.0, abc]\n")
    with pytest.raises(InputError, match="expected a number") as err:
        read_pi(wrong)
    assert "wrong.yaml" in str(err.value) and err.value.key == "value[1]"
    with pytest.raises(InputError, match="cannot read"):
        read_pi(tmp_path / "missing.yaml")
    tagged = tmp_path / "tagged.yaml"
    tagged.write_text("!!python/object/apply:os.system ['true']\n")
    with pytest.raises(
        InputError, match="tag 'tag:yaml.org,2002:python/object/apply:os.system' is not allowed"
    ):
        read_pi(tagged)
    deep = tmp_path / "deep.yaml"
    deep.write_text("type: vector\nvalue: " + "[" * 1_000 + "]" * 1_000 + "\n")
    with pytest.raises(InputError, match="nested deeper than 64 levels"):
        read_pi(deep)


def test_size_bounds(tmp_path, monkeypatch):
    big = tmp_path / "big.yaml"
    big.write_text("type: vector\nvalue: [" + ", ".join(["1.0"] * 2000) + "]\n")
    monkeypatch.setattr(eurobench, "MAX_FILE_BYTES", 1000)
    with pytest.raises(InputError, match="more than the limit"):
        read_pi(big)
    # an alias bomb: a 20 kB file that expands to 1000 matrices of 100 × 100 numbers
    row = "&r [" + ", ".join(["1.0"] * 100) + "]"
    matrix_text = "[" + ", ".join([row] + ["*r"] * 99) + "]"
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("type: vector_of_matrix\nvalue:\n- &e {value: " + matrix_text + "}\n"
                    + "- *e\n" * 999)
    monkeypatch.setattr(eurobench, "MAX_FILE_BYTES", 10**6)
    with pytest.raises(InputError, match=r"aliases \(\*r\) are not allowed"):
        read_pi(bomb)
    # without aliases: the YAML loader's node budget is 2 x MAX_NUMBERS, the PI check counts numbers
    monkeypatch.setattr(eurobench, "MAX_NUMBERS", 1000)
    big.write_text("type: vector\nvalue: [" + ", ".join(["1.0"] * 1500) + "]\n")
    with pytest.raises(InputError, match="more than 1000 numbers"):
        read_pi(big)
    big.write_text("type: vector\nvalue: [" + ", ".join(["1.0"] * 2500) + "]\n")
    with pytest.raises(InputError, match="more than 2000 values"):
        read_pi(big)


def test_metrics_csv_round_trip_and_errors(tmp_path):
    n = 5
    table = {name: np.linspace(0.0, 1.0, n) + i for i, name in enumerate(METRICS_COLUMNS)}
    table["zmp_x"][2] = np.nan
    table["extra_metric"] = np.arange(n, dtype=float)
    path = write_metrics_csv(tmp_path / "out" / "metrics.csv", table)
    assert path.read_text().splitlines()[0].split(",") == list(METRICS_COLUMNS) + ["extra_metric"]
    back = read_metrics_csv(path)
    for name, values in table.items():
        np.testing.assert_array_equal(back[name].to_numpy(), values)
    missing = dict(table)
    del missing["d_bos_fpe"]
    with pytest.raises(InputError, match="lacks") as err:
        write_metrics_csv(tmp_path / "m.csv", missing)
    assert err.value.column == "d_bos_fpe"
    lines = path.read_text().splitlines()
    lines[3] = lines[3].replace("nan", "oops", 1)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="not a number") as err:
        read_metrics_csv(path)
    assert (err.value.row, err.value.column) == (4, "zmp_x")
