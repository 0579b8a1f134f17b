"""PI outputs: EUROBENCH PI YAML files (``eurobench``) and the per-frame table (``metrics_table``,
CSV through ``float_text`` or Parquet).
"""

from pi_algorithms.outputs.eurobench import (
    matrix,
    read_pi,
    scalar,
    string,
    validate_pi,
    vector,
    vector_of_matrix,
    vector_of_vector,
    write_pi,
)
from pi_algorithms.outputs.metrics_table import (
    METRICS_COLUMNS,
    TABLE_WRITERS,
    MetricsCsvWriter,
    MetricsParquetWriter,
    TableWriter,
    open_table_writer,
    read_metrics_csv,
    write_metrics_csv,
    write_metrics_parquet,
)

__all__ = [
    "METRICS_COLUMNS",
    "TABLE_WRITERS",
    "MetricsCsvWriter",
    "MetricsParquetWriter",
    "TableWriter",
    "matrix",
    "open_table_writer",
    "read_metrics_csv",
    "read_pi",
    "scalar",
    "string",
    "validate_pi",
    "vector",
    "vector_of_matrix",
    "vector_of_vector",
    "write_metrics_csv",
    "write_metrics_parquet",
    "write_pi",
]
