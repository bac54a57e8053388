#!/usr/bin/env bash
# One command from a fresh machine: install what is missing, build, run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh
tools/build.sh
cd "${BUILD_DIR:-build}"
ctest --output-on-failure --timeout 1500
