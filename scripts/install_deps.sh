#!/usr/bin/env bash
# Installs the Debian 12 packages of every dependency package.xml declares, only those missing.
# package.xml is the one list: its keys are rosdep keys, which rosdep/debian.yaml maps to Debian
# packages (the public rosdep database is out of reach here). Needs nothing beyond a base
# system (bash, sed, awk, dpkg, apt-get), so it runs first on a brand-new machine.
# Runs as root (or with sudo); `apt-get update` runs once, only if something is missing.
#
#   install_deps.sh             build, run and test dependencies (everything the tests use)
#   install_deps.sh --no-test   build and run dependencies only (build without tests, the demo)
#   install_deps.sh --print     print "TYPE KEY DEBIAN_PACKAGE..." per declaration, install nothing
#   install_deps.sh --help
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
manifest="$root/package.xml"
rosdep_map="$root/rosdep/debian.yaml"

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
with_test=1
print_only=0
for arg in "$@"; do
  case "$arg" in
    --no-test) with_test=0 ;;
    --print) print_only=1 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "install_deps: unknown argument '$arg'" >&2; usage >&2; exit 2 ;;
  esac
done

# The dependency tags of package.xml (format 3), one "TYPE KEY" per line. doc_depend is left out.
types='buildtool_depend|build_depend|build_export_depend|depend|exec_depend'
[ "$with_test" -eq 0 ] || types="$types|test_depend"
declarations=$(sed -n -E "s#^[[:space:]]*<($types)( [^>]*)?>[[:space:]]*([^<[:space:]]+)[[:space:]]*</\\1>.*#\\1 \\3#p" \
  "$manifest")
[ -n "$declarations" ] || { echo "install_deps: no dependency in $manifest" >&2; exit 1; }

# rosdep/debian.yaml as "KEY PACKAGE..." lines: a key at column 0, its `debian: [a, b]` below.
mapping=$(awk '
  /^[A-Za-z0-9_.+-]+:[[:space:]]*$/ { key = substr($0, 1, index($0, ":") - 1); next }
  /^[[:space:]]+debian:[[:space:]]*\[/ {
    list = $0; sub(/^[^[]*\[/, "", list); sub(/\].*$/, "", list); gsub(/,/, " ", list)
    print key, list
  }' "$rosdep_map")

packages=()
unmapped=()
while read -r type key; do
  line=$(printf '%s\n' "$mapping" | awk -v k="$key" '$1 == k { $1 = ""; print; exit }')
  # shellcheck disable=SC2206  # the package names are words
  debs=($line)
  if [ ${#debs[@]} -eq 0 ]; then unmapped+=("$key"); continue; fi
  if [ "$print_only" -eq 1 ]; then echo "$type $key ${debs[*]}"; fi
  packages+=("${debs[@]}")
done <<< "$declarations"
if [ ${#unmapped[@]} -gt 0 ]; then
  echo "install_deps: package.xml declares ${unmapped[*]}, which $rosdep_map does not map" >&2
  exit 1
fi
[ "$print_only" -eq 0 ] || exit 0

mapfile -t packages < <(printf '%s\n' "${packages[@]}" | sort -u)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} Debian packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
