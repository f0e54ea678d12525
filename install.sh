#!/usr/bin/env bash
# Install viscogrow on Debian 12 (DOLFINx 0.5.2) or Debian 13 (DOLFINx 0.9), as root:
#   1. the Debian stack (DOLFINx, PETSc, MPI, gmsh, h5py, ...), only what is missing;
#   2. a virtual environment .venv made from /usr/bin/python3 --system-site-packages,
#      so that it sees Debian's DOLFINx, with viscogrow (and its test tools) installed into it.
# Safe to run again: each step is skipped when it is already done.
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")"

debian_packages=(
  python3-dolfinx python3-petsc4py python3-mpi4py python3-gmsh python3-h5py
  python3-numpy python3-scipy python3-matplotlib python3-yaml python3-sympy
  python3-venv python3-pip openmpi-bin git
)
missing=()
for package in "${debian_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" \
    || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install.sh: installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

if [ ! -x .venv/bin/python ]; then
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
# Reinstall only when the sources of the package metadata changed.
stamp=.venv/.viscogrow-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  .venv/bin/python -m pip install -q --disable-pip-version-check -e ".[test]"
  touch "$stamp"
fi
