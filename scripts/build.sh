#!/usr/bin/env bash
# Installs what is missing, then configures and builds into build/ at the repository root
# (Release, warnings are errors).
#   build.sh              with the test suites (and the test dependencies of package.xml)
#   build.sh --no-tests   without them: build and run dependencies only (the demo)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tests=ON
case "${1:-}" in
  "") ;;
  --no-tests) tests=OFF ;;
  -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
  *) echo "build.sh: unknown argument '$1' (usage: build.sh [--no-tests])" >&2; exit 2 ;;
esac
if [ "$tests" = ON ]; then "$root/scripts/install_deps.sh"; else "$root/scripts/install_deps.sh" --no-test; fi
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DIWANDER_BUILD_TESTS="$tests" \
  -DIWANDER_WARNINGS_AS_ERRORS=ON
cmake --build "$root/build" --parallel "$(nproc)"
