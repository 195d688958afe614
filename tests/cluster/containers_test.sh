#!/usr/bin/env bash
# ctest's `containers` test (label containers): scripts/containers for real, i.e. the image built
# from this checkout, the compose deployment run and checked end to end (docs/cluster.md).
# Exit 77 (ctest: skipped) on a developer's machine without Docker's Debian packages or without
# root: scripts/containers would install and start a system daemon, which a test run should not
# do unasked there. Under CI=true (CI installs every tool and runs as root) it always runs.
set -euo pipefail
script="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/scripts/containers"
if [ "${CI:-}" != true ]; then
  if [ "$(id -u)" -ne 0 ] && ! sudo -n true 2> /dev/null; then
    echo "skipped: needs root or password-less sudo (Docker); run $script as root"
    exit 77
  fi
  for p in docker.io docker-compose debootstrap; do
    if ! dpkg-query -W -f='${Status}' "$p" 2> /dev/null | grep -q "install ok installed"; then
      echo "skipped: $p is not installed; $script installs it (CI=true runs this test always)"
      exit 77
    fi
  done
fi
exec "$script"
