#!/usr/bin/env bash
# Three photonmapd replicas on 127.0.0.1:8081-8083 sharing one data directory,
# behind HAProxy on 127.0.0.1:8080 (deploy/haproxy/haproxy.cfg). Ctrl-C stops
# all four (the replicas drain: frames in flight finish).
# Usage: deploy/haproxy/run-local.sh [BUILD_DIR] [DATA_DIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build}
DATA=${2:-photonmapd-data}
PIDS=()
stop() {
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  wait || true
}
trap stop EXIT INT TERM
for port in 8081 8082 8083; do
  "$BUILD/service/photonmapd" --host 127.0.0.1 --port "$port" --data-dir "$DATA" \
    --no-build-on-upload --drain-seconds 20 --quiet &
  PIDS+=($!)
done
PM_HAPROXY_BIND=127.0.0.1:8080 PM_HAPROXY_SOCKET="${TMPDIR:-/tmp}/photonmap-haproxy.sock" \
  haproxy -db -f deploy/haproxy/haproxy.cfg &
PIDS+=($!)
echo "photonmap behind HAProxy: http://127.0.0.1:8080 (replicas :8081 :8082 :8083, data in $DATA)"
wait
