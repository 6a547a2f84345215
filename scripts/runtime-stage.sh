#!/usr/bin/env bash
# docker/Dockerfile's runtime stage, performed without Docker (there is no
# Docker engine on the development or CI machines):
#   1. install the runtime package list (docker/runtime-packages.txt);
#   2. `cmake --install` the build into a staging root (DESTDIR), prefix
#      /opt/photonmap as in the image;
#   3. check the installed binaries resolve every library, each system one from
#      a package of the runtime list, libphotonmap.so from
#      the staging root through their RPATH ($ORIGIN/../lib), with no
#      LD_LIBRARY_PATH;
#   4. start photonmapd from there as an unprivileged user (nobody when run
#      as root) with an empty environment, call /healthz and the viewer, and
#      stop it with SIGTERM (exit status 0).
# The image listens on 0.0.0.0; here it binds 127.0.0.1 (tests stay on loopback).
# Usage: scripts/runtime-stage.sh [BUILD_DIR]   (default: build; PM_SKIP_APT=1 skips step 1)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
say() { echo "runtime-stage: $*"; }
fail() { echo "runtime-stage: FAILED: $*" >&2; exit 1; }

if [ "${PM_SKIP_APT:-0}" != 1 ]; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  # shellcheck disable=SC2046
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends \
    $(grep -v '^#' docker/runtime-packages.txt) >/dev/null
  say "runtime packages installed: $(grep -vc '^#' docker/runtime-packages.txt)"
fi

STAGE=$(mktemp -d /tmp/photonmap-stage.XXXXXX)
PID=""
cleanup() {
  if [ -n "$PID" ] && kill -0 "$PID" 2>/dev/null; then kill -KILL "$PID" 2>/dev/null || true; fi
  rm -rf "$STAGE"
}
trap cleanup EXIT
chmod 755 "$STAGE"
DESTDIR="$STAGE" cmake --install "$BUILD" --prefix /opt/photonmap >/dev/null
ROOT="$STAGE/opt/photonmap"
BIN="$ROOT/bin/photonmapd"
[ -x "$BIN" ] || fail "no photonmapd installed under $ROOT/bin"
[ -f "$ROOT/share/photonmap/web/index.html" ] || fail "the web viewer is not installed under share/"

for exe in "$ROOT/bin/photonmapd" "$ROOT/bin/photonmap"; do
  readelf -d "$exe" | grep -q 'R.*PATH.*\$ORIGIN/../lib' || fail "$exe has no RPATH \$ORIGIN/../lib"
  deps=$(env -i ldd "$exe")
  if grep -q "not found" <<<"$deps"; then fail "$exe: $(grep 'not found' <<<"$deps")"; fi
  grep -q "libphotonmap.so.* => $ROOT/bin/../lib/" <<<"$deps" || fail "$exe does not load libphotonmap.so from the staging root"
done
# Every library they load from the system belongs to a package of the runtime
# list (here the -dev packages are installed too, so ldd alone would not show
# a package missing from the list).
owner_of() {
  local f
  for f in "$1" "$(readlink -f "$1")"; do
    for g in "$f" "/usr$f" "${f#/usr}"; do
      dpkg -S "$g" 2>/dev/null | head -1 | cut -d: -f1 && return 0
    done
  done
  return 1
}
if command -v dpkg >/dev/null; then
  for lib in $(env -i ldd "$ROOT/bin/photonmapd" "$ROOT/bin/photonmap" | awk '/=> \//{print $3}' | sort -u); do
    case "$lib" in "$ROOT"/*) continue ;; esac
    pkg=$(owner_of "$lib") || fail "no Debian package owns $lib"
    grep -qx "$pkg" docker/runtime-packages.txt || fail "$lib comes from $pkg, which docker/runtime-packages.txt lacks"
  done
fi
say "binaries resolve their libraries from the staging root and the runtime packages"

DATA="$STAGE/var/lib/photonmap"
mkdir -p "$DATA"
RUN_AS=()
if [ "$(id -u)" -eq 0 ]; then
  chown nobody:nogroup "$DATA"
  RUN_AS=(setpriv --reuid=nobody --regid=nogroup --clear-groups)
fi
OUT="$STAGE/stdout" LOG="$STAGE/stderr"
"${RUN_AS[@]}" env -i PATH=/usr/bin:/bin "$BIN" --host 127.0.0.1 --port 0 --data-dir "$DATA" >"$OUT" 2>"$LOG" &
PID=$!
URL=""
for _ in $(seq 1 300); do  # up to 30 s
  URL=$(sed -n 's/^listening on \(http:\/\/[^ ]*\).*/\1/p' "$OUT" | head -1)
  [ -n "$URL" ] && break
  kill -0 "$PID" 2>/dev/null || { cat "$LOG" >&2; fail "photonmapd exited at start-up"; }
  sleep 0.1
done
[ -n "$URL" ] || { cat "$LOG" >&2; fail "photonmapd did not start within 30 s"; }
USER_OF=$(ps -o user= -p "$PID" | tr -d ' ')
if [ "$(id -u)" -eq 0 ] && [ "$USER_OF" != nobody ]; then fail "photonmapd runs as $USER_OF, not nobody"; fi
HEALTH=$(curl -fsS --max-time 10 "$URL/healthz") || fail "/healthz did not answer 200"
grep -q '"status":"ok"' <<<"$HEALTH" || fail "/healthz: $HEALTH"
curl -fsS --max-time 10 "$URL/" | grep -qi "<html" || fail "the viewer is not served from share/photonmap/web"
say "photonmapd from $ROOT as $USER_OF: /healthz $HEALTH"
kill -TERM "$PID"
for _ in $(seq 1 300); do kill -0 "$PID" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$PID" 2>/dev/null; then fail "photonmapd did not stop within 30 s of SIGTERM"; fi
wait "$PID" && RC=0 || RC=$?
PID=""
[ "$RC" -eq 0 ] || { cat "$LOG" >&2; fail "photonmapd exited with $RC after SIGTERM"; }
say "ok"
