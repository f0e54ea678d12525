# Container-based CI: the Dockerfile's image for Debian 12 (DOLFINx 0.5.2) and Debian 13
# (DOLFINx 0.9), the test suite inside it serially, then the MPI tests (each runs
# `mpirun -n 2` against a serial run) and the default study under `mpirun -n 2`.
# The same locally, without a Docker engine: ../shared/tools/container-check [bookworm|trixie]
# (README, "Container").
name: ci
on:
  push:
  pull_request:
jobs:
  test:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    strategy:
      fail-fast: false
      matrix:
        debian: [bookworm, trixie]
    env:
      IMAGE: viscogrow:${{ matrix.debian }}
      MPI_ROOT: -e OMPI_ALLOW_RUN_AS_ROOT=1 -e OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 -e OMPI_MCA_rmaps_base_oversubscribe=1
    steps:
      - uses: actions/checkout@v4
      - name: Build the image
        run: docker build --build-arg DEBIAN=${{ matrix.debian }} -t "$IMAGE" .
      - name: Tests, serial
        run: docker run --rm "$IMAGE" .venv/bin/python -m pytest -m "not mpi"
      - name: Tests that compare mpirun -n 2 with a serial run
        run: docker run --rm $MPI_ROOT "$IMAGE" .venv/bin/python -m pytest -m mpi
      - name: The default study and the FEM channel under mpirun -n 2
        run: |
          docker run --rm $MPI_ROOT "$IMAGE" bash -c '
            mpirun -n 2 .venv/bin/viscogrow run --out /tmp/channel &&
            mpirun -n 2 .venv/bin/viscogrow run channel-fem --out /tmp/channel-fem'
