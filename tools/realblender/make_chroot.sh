#!/bin/bash
# A Debian trixie chroot with the distribution's Blender, Xvfb, Mesa's
# llvmpipe and xdotool: the real-Blender test target (mk/realblender.mk).
#
# Idempotent: the finished chroot is cached outside the clone, in
# $RANK1_CHROOT (default /var/cache/rank1-lattice/trixie).  It is built in
# $RANK1_CHROOT.partial and renamed only when complete; a debootstrap that
# already finished there is reused, and a finished chroot with an older
# package list is topped up in place.  When the chroot cannot be made, this
# prints one line saying why and exits 1.
#
# RANK1_CHROOT_ARCH=arm64 makes the Linux arm64 one instead (tools/arm64/,
# default /var/cache/rank1-lattice/trixie-arm64): the same trixie, run
# through qemu-user-static and binfmt_misc, headless only.
set -uo pipefail

ARCH=${RANK1_CHROOT_ARCH:-}
if [ -z "$ARCH" ]; then
    ROOT=${RANK1_CHROOT:-/var/cache/rank1-lattice/trixie}
    # python3-openimageio: Debian's blender does not pull it in, and without it
    # the image features (bake, checkerboard comparison) report OpenImageIO missing.
    # libegl1, libegl-mesa0: EEVEE renders in background mode through EGL (llvmpipe).
    PACKAGES="blender python3-openimageio xvfb xauth libgl1-mesa-dri libegl1 libegl-mesa0 xdotool x11-utils x11-apps python3-numpy python3-pytest"
else
    ROOT=${RANK1_CHROOT:-/var/cache/rank1-lattice/trixie-$ARCH}
    PACKAGES="blender python3-openimageio python3-numpy python3-pytest"
fi
PARTIAL=$ROOT.partial
LOG=$ROOT.log

fail() { echo "make_chroot: cannot make the Debian trixie${ARCH:+ $ARCH} chroot for the real-Blender tests: $* (log: $LOG)" >&2; exit 1; }
complete() { [ -x "$ROOT/usr/bin/blender" ] && [ "$(sed -n 2p "$ROOT/.rank1-complete" 2>/dev/null)" = "$PACKAGES" ]; }
mounted_under() { awk -v p="$1/" 'index($2, p) == 1' /proc/mounts | grep -q .; }

if [ "${1:-}" = --remove ]; then    # unmount the wrapper's bind mounts first: never rm -rf through /work
    for dir in "$ROOT" "$PARTIAL"; do
        awk -v p="$dir/" 'index($2, p) == 1 {print $2}' /proc/mounts | sort -r | while read -r m; do umount -l "$m"; done
        mounted_under "$dir" && fail "cannot unmount everything under $dir"
        rm -rf "$dir"
    done
    exit 0
fi
host_install() {    # a fresh machine: the host's apt has them
    echo "apt-get install $*" >>"$LOG"
    { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=300 install -y --no-install-recommends "$@"; } >>"$LOG" 2>&1 \
        || fail "apt-get install $* on the host failed"
}
# A foreign architecture's programs run through qemu, registered with
# binfmt_misc (with its fix-binary flag, so the chroot needs no qemu of its
# own); after a reboot binfmt_misc is unmounted again, so this runs every time.
emulate() {
    local qemu
    case $ARCH in arm64) qemu=qemu-aarch64 ;; *) fail "no qemu known for architecture $ARCH" ;; esac
    [ "$(head -1 /proc/sys/fs/binfmt_misc/$qemu 2>/dev/null)" = enabled ] && return
    [ "$(id -u)" = 0 ] || fail "needs root to enable $qemu in binfmt_misc"
    command -v update-binfmts >/dev/null && [ -x /usr/bin/$qemu-static ] || host_install qemu-user-static binfmt-support
    mountpoint -q /proc/sys/fs/binfmt_misc || mount -t binfmt_misc binfmt_misc /proc/sys/fs/binfmt_misc \
        || fail "cannot mount binfmt_misc on /proc/sys/fs/binfmt_misc"
    update-binfmts --enable $qemu >>"$LOG" 2>&1
    [ "$(head -1 /proc/sys/fs/binfmt_misc/$qemu 2>/dev/null)" = enabled ] || fail "update-binfmts --enable $qemu did not register it"
}
# the log's folder first: on a fresh machine nothing has made it, and emulate's host
# install writes the log before the chroot is begun
mkdir -p "$(dirname "$ROOT")" 2>/dev/null || fail "cannot create $(dirname "$ROOT")"
[ -z "$ARCH" ] || emulate
complete && exit 0
[ "$(id -u)" = 0 ] || fail "needs root (debootstrap, chroot and bind mounts)"
command -v debootstrap >/dev/null || host_install debootstrap
exec 9>"$ROOT.lock" && flock 9 || fail "cannot lock $ROOT.lock"
complete && exit 0                                # made while we waited for the lock

# Debian's registry as the host's apt sources name it (deb822 or one-line).
mirror() {
    local uri
    uri=$(sed -n 's/^URIs:[[:space:]]*\([^[:space:]]*\/debian\)\/\?$/\1/p' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -1)
    [ -n "$uri" ] || uri=$(sed -n 's/^deb[[:space:]]\+\(\[[^]]*\][[:space:]]\+\)\?\([^[:space:]]*\/debian\)\/\?[[:space:]].*/\2/p' /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null | head -1)
    echo "${uri:-http://deb.debian.org/debian}"
}
MIRROR=$(mirror)

if [ -e "$ROOT/.rank1-complete" ]; then
    TARGET=$ROOT                                  # top up the finished chroot
else
    TARGET=$PARTIAL
    # debootstrap deletes $target/debootstrap when it finishes successfully.
    if ! { [ -x "$PARTIAL/usr/bin/apt-get" ] && [ ! -d "$PARTIAL/debootstrap" ]; }; then
        # Never rm -rf through a bind mount of the host's folders.
        mounted_under "$PARTIAL" && fail "$PARTIAL has mounts inside; unmount them first"
        rm -rf "$PARTIAL"
        echo "debootstrap ${ARCH:+--arch=$ARCH }--variant=minbase trixie $PARTIAL $MIRROR" >>"$LOG"
        debootstrap ${ARCH:+--arch=$ARCH} --variant=minbase trixie "$PARTIAL" "$MIRROR" >>"$LOG" 2>&1 \
            || fail "debootstrap ${ARCH:+--arch=$ARCH }trixie from $MIRROR failed"
    fi
fi

ours=()
cleanup() { local m; for m in "${ours[@]}"; do umount -l "$m"; done; ours=(); }
trap cleanup EXIT
for m in proc dev dev/pts; do
    mountpoint -q "$TARGET/$m" && continue
    if [ $m = proc ]; then mount -t proc proc "$TARGET/proc"; else mount --bind "/$m" "$TARGET/$m"; fi \
        || fail "cannot mount /$m in the chroot"
    ours=("$TARGET/$m" "${ours[@]}")
done
cp /etc/resolv.conf "$TARGET/etc/resolv.conf"
ln -sf /proc/self/mounts "$TARGET/etc/mtab"      # Blender lists mounted file systems
echo "deb $MIRROR trixie main" >"$TARGET/etc/apt/sources.list"
in_chroot() { chroot "$TARGET" env DEBIAN_FRONTEND=noninteractive LC_ALL=C "$@" >>"$LOG" 2>&1; }
in_chroot apt-get update || fail "apt-get update in the chroot failed ($MIRROR)"
in_chroot apt-get install -y --no-install-recommends $PACKAGES || fail "apt-get install $PACKAGES failed"
in_chroot apt-get clean
version=$(chroot "$TARGET" /usr/bin/blender --version 2>/dev/null | head -1)
[ -n "$version" ] || fail "the chroot's /usr/bin/blender does not run"
printf '%s\n%s\n' "$version" "$PACKAGES" >"$TARGET/.rank1-complete"
cleanup
trap - EXIT
if [ "$TARGET" = "$PARTIAL" ]; then
    [ -e "$ROOT" ] && fail "$ROOT exists but is not a finished chroot; remove it"
    mv "$PARTIAL" "$ROOT" || fail "cannot rename $PARTIAL to $ROOT"
fi
echo "made $ROOT: $version"
