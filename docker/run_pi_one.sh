#!/bin/sh
# run_pi of a one-PI image (EUROBENCH style): the PI is fixed at build time in $PIBENCH_PI_NAME,
# so `run_pi /in/pos.csv ... /out` runs it; `run_pi <PI_NAME> /in/... /out` is accepted as well.
set -eu
if [ "${1:-}" = "$PIBENCH_PI_NAME" ]; then
  shift
fi
exec "${PIBENCH_RUN_PI:-/opt/venv/bin/run_pi}" "$PIBENCH_PI_NAME" "$@"
