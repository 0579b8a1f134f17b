# syntax=docker/dockerfile:1
# pibench: one image for the service (API + workers) and for the PI programs.
#
#   docker build -t pibench:0.1.0 .                                    # service + generic PI image
#   docker build --target pi --build-arg PI_NAME=zmp -t pibench-pi-zmp:0.1.0 .   # one image per PI
#
#   docker run --rm -v $PWD/in:/in:ro -v $PWD/out:/out pibench:0.1.0 run_pi <PI_NAME> /in/pos.csv ... /out
#   docker run --rm -v $PWD/in:/in:ro -v $PWD/out:/out pibench-pi-zmp:0.1.0 run_pi /in/pos.csv ... /out
#
#   docker/build_images.sh          # all of the above with docker or podman, offline base if need be
#
# Dependencies are the exact versions of constraints.txt (docker/freeze_constraints.py). The base
# image is pinned to the interpreter the test suite runs on; see docs/deployment.md for pinning it
# by digest as well. Any Debian bookworm image with `python` (3.11) and its venv module works as
# PYTHON_IMAGE (docker/build_images.sh makes one with debootstrap when no registry is reachable).

ARG PYTHON_IMAGE=python:3.11.7-slim-bookworm

# ---------------------------------------------------------------- wheel: the project, built
# The image installs the wheel like any user would (no source tree, no editable install): the
# protocols and samples are package data (pi_algorithms/data, pi_algorithms.bundled). Built with
# the pinned setuptools and wheel, offline (no build isolation).
FROM ${PYTHON_IMAGE} AS wheel
ENV PIP_NO_CACHE_DIR=1 PIP_DISABLE_PIP_VERSION_CHECK=1
WORKDIR /src
COPY constraints.txt ./
RUN python -m venv /opt/build \
 && /opt/build/bin/pip install --only-binary=:all: -c constraints.txt setuptools wheel
COPY pyproject.toml README.md ./
COPY pi_algorithms ./pi_algorithms
COPY simulation ./simulation
COPY app ./app
COPY protocols ./protocols
COPY sample_data ./sample_data
RUN /opt/build/bin/pip wheel --no-deps --no-build-isolation --no-index -w /dist .

# ---------------------------------------------------------------- runtime: the virtualenv with pins
# One stage: every dependency is a binary wheel (nothing is compiled, so there are no build tools
# to leave behind), and each layer is cached on small inputs: the pins, then the sources. A
# source change rebuilds the last layers only; the per-PI targets reuse all of them.
FROM ${PYTHON_IMAGE} AS runtime
ARG PIBENCH_UID=10001
ENV PATH=/opt/venv/bin:$PATH \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    MPLCONFIGDIR=/tmp/matplotlib \
    PIBENCH_DATA_DIR=/data
# the Pinocchio wheel links the GNU OpenMP runtime (libgomp.so.1), which slim bases lack; its
# version is the one of the base image's Debian release
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends libgomp1 \
 && rm -rf /var/lib/apt/lists/* \
 && groupadd --system --gid ${PIBENCH_UID} pibench \
 && useradd --system --uid ${PIBENCH_UID} --gid pibench --home-dir /home/pibench --create-home \
      --shell /usr/sbin/nologin pibench \
 && mkdir -p /data /in /out \
 && chown pibench:pibench /data /out
WORKDIR /opt/pibench
# dependencies first: this layer is rebuilt only when the pins change
COPY constraints.txt ./
RUN python -m venv /opt/venv \
 && pip install --only-binary=:all: -r constraints.txt
# the project itself: its wheel (the sources stay in the wheel stage)
COPY --from=wheel /dist/ /tmp/dist/
# the docker runner starts the batch entry point as a script (none of the service imported):
# /opt/pibench/zygote.py links to the installed copy
RUN pip install --no-deps --no-index -c constraints.txt /tmp/dist/pibench-*.whl \
 && rm -rf /tmp/dist \
 && ln -s "$(python -c 'import importlib.util; print(importlib.util.find_spec("app").submodule_search_locations[0])')/jobs/runners/zygote.py" \
      /opt/pibench/zygote.py
USER ${PIBENCH_UID}:${PIBENCH_UID}
# smoke test: one PI on the bundled sample (the installed package's data), as the image's user,
# from a folder without sources, and the docker runner's batch entry point
# (app.jobs.runners.docker.IMAGE_ZYGOTE); an image whose PIs cannot start (a missing shared
# library, a broken install) fails to build here
RUN s="$(python -c 'from pi_algorithms.bundled import SAMPLES, bundled_path; print(bundled_path(SAMPLES))')/reemc_sts" \
 && t="$s/477_104" \
 && run_pi zmp "$t/pos.csv" "$t/vel.csv" "$t/acc.csv" "$t/trq.csv" "$t/ftl.csv" "$t/ftr.csv" \
      "$s/robot.yaml" "$s/reemc_identified.urdf" /tmp/smoke \
 && test -s /tmp/smoke/zmp_bos_distance_mean.yaml \
 && python -P /opt/pibench/zygote.py --batch '[]' pi_algorithms.preload \
 && rm -rf /tmp/smoke /tmp/matplotlib
LABEL org.opencontainers.image.title="pibench" \
      org.opencontainers.image.description="Humanoid benchmarking PIs (EUROBENCH run_pi) and their service" \
      org.opencontainers.image.licenses="BSD-2-Clause"

# ---------------------------------------------------------------- pi: one image per PI (EUROBENCH)
# `run_pi /in/... /out` runs the PI baked in; `run_pi <PI_NAME> /in/... /out` works as well.
FROM runtime AS pi
ARG PI_NAME
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
RUN test -n "${PI_NAME}" || { echo "build with --build-arg PI_NAME=<name> (see 'pibench list-pis')" >&2; exit 1; } \
 && pibench list-pis | grep "^${PI_NAME}:" >/dev/null
COPY --chmod=0755 docker/run_pi_one.sh /opt/pi/bin/run_pi
ENV PATH=/opt/pi/bin:$PATH \
    PIBENCH_PI_NAME=${PI_NAME}
LABEL org.eurobench.pi="${PI_NAME}"
WORKDIR /out
HEALTHCHECK NONE
CMD ["run_pi", "--help"]

# ---------------------------------------------------------------- service (default target)
FROM runtime AS service
EXPOSE 8000
HEALTHCHECK --interval=15s --timeout=5s --start-period=30s --retries=3 \
  CMD ["python", "-c", "import urllib.request, sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/api/v1/health', timeout=4).status != 200)"]
CMD ["pibench", "serve", "--host", "0.0.0.0", "--port", "8000"]
