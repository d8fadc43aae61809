#!/usr/bin/env bash
# The test command of README.md and CI: installs what is missing, builds into build/, runs CTest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh"
cd "$root/build"
ctest --output-on-failure --timeout 600 --parallel "$(nproc)"
