#!/usr/bin/env bash
# Builds docker/Dockerfile into a real image with Podman (no Docker engine or
# registry needed) and checks the image from its own root file system:
#   1. tools: installs podman and debootstrap when missing;
#   2. base images: the Dockerfile's FROM images (debian:12, debian:12-slim)
#      cannot be pulled here, so a debootstrap --variant=minbase bookworm root
#      is made once, kept as a tarball in $PM_IMAGE_CACHE, and imported under
#      both names (both are the same minbase root);
#   3. build: podman build --format docker (OCI drops HEALTHCHECK), isolation
#      chroot, never pulling, nice 19; ccache persists in the build's cache
#      mount, layers in Podman's storage; the build stage is tagged as well
#      ($PM_BUILD_IMAGE) and the images a build replaces are removed, so that
#      the storage stays the size of one build while the layers stay cached;
#   4. config: user 10001:10001, the entrypoint, port 8080, the volume and the
#      HEALTHCHECK are in the image's configuration;
#   5. libraries: `podman image mount` gives the image's root; there, `ldd`
#      resolves every library of photonmap and photonmapd (libphotonmap.so
#      through their RPATH, the rest from packages of
#      docker/runtime-packages.txt: a library missing from that list is
#      missing from the image), every package of that list but curl (for the
#      HEALTHCHECK) gives one of them, and no -dev package or compiler is
#      installed;
#   6. service: the image's entrypoint, chrooted into that root as uid/gid
#      10001 with the image's environment, a tmpfs /tmp and a fresh directory
#      bind-mounted on the volume, bound to 127.0.0.1 on a free port: /healthz
#      (also with the image's own curl, as its HEALTHCHECK does), the viewer,
#      a scene upload, a 64x64 preview frame that must be a PNG, then SIGTERM
#      and exit status 0.
# `podman run` is not used: it fails on these machines' cgroups. Everything
# is bounded in time; mounts, the process and the image mount are undone on
# exit. Needs root (rootful Podman, mounts, chroot); re-runs itself with sudo.
# Usage: scripts/image-build.sh
#   PM_IMAGE=photonmap/photonmapd:ci         the tag to build
#   PM_BUILD_IMAGE=photonmap/photonmapd-build:ci  the tag of its build stage
#   PM_IMAGE_CACHE=/var/cache/photonmap-image where the base root tarball is kept
#   PM_REFRESH_BASE=1                         debootstrap and import the base again
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "image-build: FAILED: needs root (rootful podman, mounts, chroot), and sudo is not installed" >&2; exit 1; }
  exec sudo --preserve-env=PM_IMAGE,PM_BUILD_IMAGE,PM_IMAGE_CACHE,PM_REFRESH_BASE -- "$0" "$@"
fi

IMAGE=${PM_IMAGE:-photonmap/photonmapd:ci}
BUILD_IMAGE=${PM_BUILD_IMAGE:-photonmap/photonmapd-build:ci}
CACHE=${PM_IMAGE_CACHE:-/var/cache/photonmap-image}
SUITE=bookworm
MIRROR=http://deb.debian.org/debian
BASE=localhost/debian:12
BASE_SLIM=localhost/debian:12-slim
TARBALL=$CACHE/debian-12-minbase.tar
IMAGE_PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
LOGDIR=build/image-build
mkdir -p "$LOGDIR"

say() { echo "image-build: $*"; }
fail() { echo "image-build: FAILED: $*" >&2; exit 1; }
TIMES=()
PHASE="" PHASE_T0=0
phase() {
  if [ -n "$PHASE" ]; then
    TIMES+=("$(printf '%-10s %4ds' "$PHASE" $(($(date +%s) - PHASE_T0)))")
  fi
  PHASE=$1 PHASE_T0=$(date +%s)
}
T_START=$(date +%s)

# Everything below that must be undone on exit.
PID="" TMP="" ROOT="" ROOTFS="" MOUNTED_IMAGE=0
umount_under() {  # every mount below $1, deepest first
  local m
  awk -v p="$1" 'index($2, p "/") == 1 {print $2}' /proc/self/mounts | sort -r |
    while read -r m; do
      umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || echo "image-build: could not unmount $m" >&2
    done
}
cleanup() {
  if [ -n "$PID" ] && kill -0 "$PID" 2>/dev/null; then kill -KILL "$PID" 2>/dev/null || true; wait "$PID" 2>/dev/null || true; fi
  if [ -n "$ROOT" ]; then umount_under "$ROOT"; fi
  if [ "$MOUNTED_IMAGE" = 1 ]; then podman image unmount "$IMAGE" >/dev/null 2>&1 || true; fi
  if [ -n "$ROOTFS" ]; then umount_under "$ROOTFS"; rm -rf "$ROOTFS" "$TARBALL.tmp"; fi
  if [ -n "$TMP" ]; then rm -rf "$TMP"; fi
}
trap cleanup EXIT
TMP=$(mktemp -d /tmp/photonmap-image.XXXXXX)

# 1. Tools. apt-get update only when installing from the current lists fails.
phase tools
need=()
command -v podman >/dev/null || need+=(podman)
command -v debootstrap >/dev/null || need+=(debootstrap)
command -v curl >/dev/null || need+=(curl)
if [ "${#need[@]}" -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  say "installing ${need[*]}"
  if ! apt-get install -y --no-install-recommends "${need[@]}" >"$LOGDIR/apt.log" 2>&1; then
    { apt-get update && apt-get install -y --no-install-recommends "${need[@]}"; } >"$LOGDIR/apt.log" 2>&1 \
      || { tail -20 "$LOGDIR/apt.log" >&2; fail "could not install ${need[*]}"; }
  fi
fi
say "$(podman --version), debootstrap $(dpkg-query -W -f '${Version}' debootstrap)"

# 2. Base images, from a cached debootstrap root.
phase base
if [ "${PM_REFRESH_BASE:-0}" = 1 ]; then
  rm -f "$TARBALL"
  podman image rm -f "$BASE" "$BASE_SLIM" >/dev/null 2>&1 || true
fi
if podman image exists "$BASE" && podman image exists "$BASE_SLIM"; then
  say "base images $BASE and $BASE_SLIM exist"
else
  if [ ! -s "$TARBALL" ]; then
    mkdir -p "$CACHE"
    ROOTFS=$(mktemp -d "$CACHE/rootfs.XXXXXX")
    say "debootstrap --variant=minbase $SUITE (log: $LOGDIR/debootstrap.log)"
    timeout 1200 debootstrap --variant=minbase "$SUITE" "$ROOTFS" "$MIRROR" >"$LOGDIR/debootstrap.log" 2>&1 \
      || { tail -20 "$LOGDIR/debootstrap.log" >&2; fail "debootstrap failed"; }
    # As Debian's own images: updates and security in deb822 sources, no lists
    # or downloaded packages left behind.
    rm -rf "$ROOTFS"/var/cache/apt/archives/*.deb "$ROOTFS"/var/lib/apt/lists/* "$ROOTFS/etc/apt/sources.list"
    cat >"$ROOTFS/etc/apt/sources.list.d/debian.sources" <<EOF
Types: deb
URIs: http://deb.debian.org/debian
Suites: $SUITE $SUITE-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: http://deb.debian.org/debian-security
Suites: $SUITE-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
    tar --numeric-owner -C "$ROOTFS" -cf "$TARBALL.tmp" .
    mv "$TARBALL.tmp" "$TARBALL"
    umount_under "$ROOTFS"; rm -rf "$ROOTFS"; ROOTFS=""
  else
    say "debootstrap root cached: $TARBALL"
  fi
  podman image rm -f "$BASE" "$BASE_SLIM" >/dev/null 2>&1 || true
  podman import --change "ENV PATH=$IMAGE_PATH" --change 'CMD ["bash"]' "$TARBALL" "$BASE" >"$LOGDIR/import.log" 2>&1 \
    || { cat "$LOGDIR/import.log" >&2; fail "podman import of $TARBALL failed"; }
  podman tag "$BASE" "$BASE_SLIM"
  say "imported $BASE and $BASE_SLIM ($(du -m "$TARBALL" | cut -f1) MB root)"
fi

# 3. The image. The build stage is tagged too, so that its layers are never
# dangling; the images this build replaces are removed with the layers only
# they used (podman rmi prunes dangling parents), so the storage does not grow
# with every run, while unchanged layers stay cached.
phase build
image_id() { podman image inspect --format '{{.Id}}' "$1" 2>/dev/null || true; }
OLD_IDS="$(image_id "$BUILD_IMAGE") $(image_id "$IMAGE")"
say "podman build -t $IMAGE (log: $LOGDIR/build.log)"
build() { timeout 2400 nice -n 19 podman build --isolation chroot --pull=never --format docker -f docker/Dockerfile "$@" .; }
if ! { build --target build -t "$BUILD_IMAGE" && build -t "$IMAGE"; } >"$LOGDIR/build.log" 2>&1; then
  tail -40 "$LOGDIR/build.log" >&2
  fail "podman build failed"
fi
if grep -qE '^ *Hits:' "$LOGDIR/build.log"; then
  say "compiled; ccache: $(grep -E '^ *(Hits|Misses):' "$LOGDIR/build.log" | head -2 | tr -s ' ' | tr '\n' ';')"
fi
steps=$(grep -cE '^(\[[0-9]/[0-9]\] )?STEP ' "$LOGDIR/build.log" || true)
cached=$(grep -c '^--> Using cache' "$LOGDIR/build.log" || true)
removed=0
for id in $OLD_IDS; do
  case " $(image_id "$BUILD_IMAGE") $(image_id "$IMAGE") " in *" $id "*) continue ;; esac
  podman rmi "$id" >/dev/null 2>&1 && removed=$((removed + 1))
done
say "built $IMAGE and $BUILD_IMAGE: $steps steps, $cached from the layer cache; $removed replaced images removed"

# 4. The image's configuration.
phase config
cfg() { podman image inspect --format "$1" "$IMAGE"; }
[ "$(cfg '{{.Config.User}}')" = 10001:10001 ] || fail "the image's user is '$(cfg '{{.Config.User}}')', not 10001:10001"
ENTRY=$(cfg '{{index .Config.Entrypoint 0}}')
[ "$ENTRY" = /opt/photonmap/bin/photonmapd ] || fail "the entrypoint is '$ENTRY'"
cfg '{{json .Config.ExposedPorts}}' | grep -q '"8080/tcp"' || fail "port 8080 is not exposed"
cfg '{{json .Config.Volumes}}' | grep -q '"/var/lib/photonmap"' || fail "/var/lib/photonmap is not a volume"
cfg '{{json .Config.Healthcheck}}' | grep -q 'healthz' || fail "the image has no HEALTHCHECK (built as OCI?)"
say "config: user 10001:10001, entrypoint $ENTRY $(cfg '{{join .Config.Cmd " "}}'), HEALTHCHECK on /healthz"

# 5. Inside the image's root: libraries and packages.
phase libraries
ROOT=$(podman image mount "$IMAGE")
MOUNTED_IMAGE=1
[ -d "$ROOT/opt/photonmap/bin" ] || fail "podman image mount gave '$ROOT' without /opt/photonmap/bin"
# What a container runtime provides: /proc, a minimal /dev, a writable /tmp.
mount -t proc proc "$ROOT/proc"
mount -t tmpfs -o mode=755,size=1m tmpfs "$ROOT/dev"
for dev in null:1:3 zero:1:5 full:1:7 random:1:8 urandom:1:9; do
  IFS=: read -r name major minor <<<"$dev"
  mknod -m 666 "$ROOT/dev/$name" c "$major" "$minor"
done
mount -t tmpfs -o mode=1777,size=64m tmpfs "$ROOT/tmp"
in_image() { env -i PATH="$IMAGE_PATH" chroot "$ROOT" "$@"; }
[ -f "$ROOT/opt/photonmap/share/photonmap/web/index.html" ] || fail "the viewer is not installed under share/"
for exe in /opt/photonmap/bin/photonmapd /opt/photonmap/bin/photonmap; do
  deps=$(in_image ldd "$exe") || fail "ldd $exe failed inside the image: $deps"
  if grep -q "not found" <<<"$deps"; then
    fail "$exe inside the image: $(grep 'not found' <<<"$deps" | tr -s ' \t' ' ') (docker/runtime-packages.txt is incomplete)"
  fi
  grep -q "libphotonmap.so.* => /opt/photonmap/bin/../lib/" <<<"$deps" || fail "$exe does not load libphotonmap.so through its RPATH"
done
owner_of() {  # the package owning library $1 in the image (dpkg names /lib or /usr/lib)
  local f g
  for f in "$1" "$(in_image readlink -f "$1")"; do
    for g in "$f" "/usr$f" "${f#/usr}"; do
      in_image dpkg-query -S "$g" 2>/dev/null | head -1 | cut -d: -f1 && return 0
    done
  done
  return 1
}
nlibs=0 used=""
for lib in $(in_image ldd /opt/photonmap/bin/photonmapd /opt/photonmap/bin/photonmap | awk '/=> \//{print $3}' | sort -u); do
  case "$lib" in /opt/photonmap/*) continue ;; esac
  pkg=$(owner_of "$lib") || fail "no package in the image owns $lib"
  grep -qx "$pkg" docker/runtime-packages.txt || fail "$lib comes from $pkg, which docker/runtime-packages.txt lacks"
  nlibs=$((nlibs + 1)) used="$used $pkg "
done
# And the other way round: every listed package is loaded (curl is there for
# the HEALTHCHECK).
while read -r pkg; do
  case "$pkg" in curl | '#'* | '') continue ;; esac
  case "$used" in *" $pkg "*) ;; *) fail "docker/runtime-packages.txt lists $pkg, but neither binary loads a library of it" ;; esac
done <docker/runtime-packages.txt
# shellcheck disable=SC2016  # ${Package} is dpkg-query's, not the shell's
devs=$(in_image dpkg-query -W -f '${Package}\n' | grep -E -- '-dev$|^(g\+\+|gcc|cpp|cmake|ninja-build|ccache)(-[0-9]+)?$' || true)
[ -z "$devs" ] || fail "build packages in the runtime image: $(tr '\n' ' ' <<<"$devs")"
say "libraries: both binaries resolve everything inside the image ($nlibs system libraries, each from docker/runtime-packages.txt, which lists nothing more); no -dev package or compiler"

# 6. The service, started as the image starts it (entrypoint, user 10001).
phase service
DATA=$TMP/data
mkdir -p "$DATA"
chown 10001:10001 "$DATA"
mount --bind "$DATA" "$ROOT/var/lib/photonmap"
OUT=$TMP/stdout LOG=$TMP/stderr
env -i PATH="$IMAGE_PATH" HOME=/var/lib/photonmap \
  chroot --userspec=10001:10001 "$ROOT" "$ENTRY" --host 127.0.0.1 --port 0 --data-dir /var/lib/photonmap \
  >"$OUT" 2>"$LOG" &
PID=$!
URL=""
for _ in $(seq 1 300); do  # up to 30 s
  URL=$(sed -n 's/^listening on \(http:\/\/[^ ]*\).*/\1/p' "$OUT" | head -1)
  [ -n "$URL" ] && break
  kill -0 "$PID" 2>/dev/null || { cat "$LOG" >&2; fail "photonmapd exited at start-up"; }
  sleep 0.1
done
[ -n "$URL" ] || { cat "$LOG" >&2; fail "photonmapd did not say where it listens within 30 s"; }
case "$URL" in http://127.0.0.1:*) ;; *) fail "photonmapd listens on $URL, not 127.0.0.1" ;; esac
ids=$(awk '/^Uid:/{u=$2} /^Gid:/{g=$2} END{print u ":" g}' "/proc/$PID/status")
[ "$ids" = 10001:10001 ] || fail "photonmapd runs as uid:gid $ids, not 10001:10001"
HEALTH=""
for _ in $(seq 1 30); do  # up to 30 s
  HEALTH=$(curl -fsS --max-time 2 "$URL/healthz" 2>/dev/null) && break
  sleep 1
done
grep -q '"status":"ok"' <<<"$HEALTH" || { cat "$LOG" >&2; fail "/healthz did not answer ok within 30 s: $HEALTH"; }
in_image curl -fsS --max-time 5 -o /dev/null "$URL/healthz" || fail "the image's own curl (its HEALTHCHECK) cannot reach /healthz"
curl -fsS --max-time 10 "$URL/" | grep -qi "<html" || fail "the viewer is not served at /"
SCENE=scenes/cornell-plastic/cornell-plastic.gltf
ANSWER=$(curl -fsS --max-time 60 -X POST -H 'Content-Type: model/gltf+json' --data-binary "@$SCENE" \
           "$URL/v1/scenes?quality=preview&name=image-check") || fail "POST /v1/scenes with $SCENE failed"
ID=$(sed -n 's/.*"id" *: *"\([^"]*\)".*/\1/p' <<<"$ANSWER")
[ -n "$ID" ] || fail "no scene id in: $ANSWER"
FRAME=$TMP/frame.png
curl -fsS --max-time 180 -o "$FRAME" "$URL/v1/scenes/$ID/frame?width=64&height=64&quality=preview&wait=150" \
  || { tail -20 "$LOG" >&2; fail "GET /v1/scenes/$ID/frame failed"; }
[ "$(od -An -tx1 -N8 "$FRAME" | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "the frame is not a PNG"
read -r w0 w1 w2 w3 h0 h1 h2 h3 <<<"$(od -An -tu1 -j16 -N8 "$FRAME")"
size="$(((w0 << 24) | (w1 << 16) | (w2 << 8) | w3))x$(((h0 << 24) | (h1 << 16) | (h2 << 8) | h3))"
[ "$size" = 64x64 ] || fail "the frame is $size, not 64x64"
stored=$(find "$DATA" -type f | wc -l)
[ "$stored" -gt 0 ] || fail "nothing was written to the volume /var/lib/photonmap"
say "service: $URL as uid:gid $ids, /healthz $HEALTH, viewer, scene $ID, 64x64 PNG frame ($(stat -c %s "$FRAME") bytes), $stored files in the volume"
kill -TERM "$PID"
for _ in $(seq 1 300); do kill -0 "$PID" 2>/dev/null || break; sleep 0.1; done  # up to 30 s
kill -0 "$PID" 2>/dev/null && fail "photonmapd did not stop within 30 s of SIGTERM"
wait "$PID" && RC=0 || RC=$?
PID=""
[ "$RC" -eq 0 ] || { tail -20 "$LOG" >&2; fail "photonmapd exited with $RC after SIGTERM"; }
say "SIGTERM: exit status 0"
phase ""  # closes the last phase

SIZE=$(cfg '{{.Size}}')
say "image $IMAGE ($(cfg '{{.Id}}' | cut -c1-12)): $((SIZE / 1000000)) MB"
for t in "${TIMES[@]}"; do say "  $t"; done
say "ok in $(($(date +%s) - T_START)) s"
