#!/usr/bin/env bash
# Create .venv and install ngt_fullcar (editable) into it, with everything it needs.
#   bash tools/bootstrap.sh        the package (run the scenarios)
#   bash tools/bootstrap.sh test   the package with the test, docs, Dask and optimization extras,
#                                  and the system tools the full tests use
# Works on a fresh Debian with python3.11 and gcc: if the venv module is missing
# (Debian ships it as python3-venv), it is installed with apt-get when we are root; so are,
# with "test", valgrind (the FMU's leak check), cmake (the FMU's CMake build) and chromium
# (the report's browser test), when they are missing.
set -euo pipefail
cd "$(dirname "$0")/.."
extra=""
[ "${1:-}" = "test" ] && extra="[dev]"
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  if ! "$PY" -m venv .venv >/dev/null 2>&1; then
    rm -rf .venv
    if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
      ver=$("$PY" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
      apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "python${ver}-venv" >/dev/null \
        || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null
      "$PY" -m venv .venv
    else
      echo "bootstrap: '$PY -m venv' failed; install python3-venv (Debian) and retry" >&2
      exit 1
    fi
  fi
fi
if [ -n "$extra" ]; then
  need=()
  command -v valgrind >/dev/null || need+=(valgrind)
  command -v cmake >/dev/null || need+=(cmake)
  command -v chromium >/dev/null || need+=(chromium)
  if [ ${#need[@]} -gt 0 ]; then
    if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
      { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null; } \
        || echo "bootstrap: could not install ${need[*]}; the tests that use them will fail" >&2
    else
      echo "bootstrap: ${need[*]} missing (install them with apt as root); the tests that use them will fail" >&2
    fi
  fi
fi
.venv/bin/python -m pip install -q --upgrade pip >/dev/null
.venv/bin/python -m pip install -q -e ".${extra}"
echo "bootstrap: ngt_fullcar installed in .venv${extra:+ with $extra}"
