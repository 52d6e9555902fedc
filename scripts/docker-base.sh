#!/bin/sh
# docker-base.sh — a debian:12 base without an image registry.
#
#   sh scripts/docker-base.sh [--rootfs-only]
#
# Makes a minimal Debian 12 root filesystem with debootstrap from this
# machine's own Debian mirror (the first "deb"/"URIs" entry of
# /etc/apt/sources.list*), caches it as a tarball, and (unless
# --rootfs-only) imports it as the Docker image debian:12. Both steps are
# skipped when their result exists, so a second run costs nothing; a machine
# that can pull from a registry does not need this at all.
#
# Cache: $FIELDSIM_CACHE (default /var/cache/fieldsim)/debian-bookworm-minbase.tar
# Prints the tarball's path on stdout. Needs root (debootstrap, docker).
set -eu
CACHE=${FIELDSIM_CACHE:-/var/cache/fieldsim}
TAR="$CACHE/debian-bookworm-minbase.tar"
IMAGE=${FIELDSIM_BASE_IMAGE:-debian:12}

mirror() {
    # deb822 sources first (Debian 12 default), then one-line sources.list
    for f in /etc/apt/sources.list.d/*.sources; do
        [ -f "$f" ] || continue
        awk '/^URIs:/ { for (i = 2; i <= NF; i++) if ($i !~ /security/) { print $i; exit } }' "$f"
    done | head -n1
    for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
        [ -f "$f" ] || continue
        awk '$1 == "deb" && $0 !~ /security/ { for (i = 2; i <= NF; i++) if ($i ~ /^https?:/) { print $i; exit } }' "$f"
    done | head -n1
}

if [ ! -s "$TAR" ]; then
    command -v debootstrap >/dev/null || {
        echo "docker-base: installing debootstrap" >&2
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap >/dev/null
    }
    URL=$(mirror | head -n1)
    [ -n "$URL" ] || { echo "docker-base: no Debian mirror in /etc/apt/sources.list*" >&2; exit 1; }
    mkdir -p "$CACHE"
    DIR=$(mktemp -d "$CACHE/rootfs.XXXXXX")
    trap 'rm -rf "$DIR"' EXIT INT TERM
    echo "docker-base: debootstrap --variant=minbase bookworm from $URL" >&2
    debootstrap --variant=minbase bookworm "$DIR" "$URL" >"$CACHE/debootstrap.log" 2>&1 ||
        { tail -n 20 "$CACHE/debootstrap.log" >&2; exit 1; }
    # the same mirror inside, and no package caches in the image
    echo "deb $URL bookworm main" >"$DIR/etc/apt/sources.list"
    rm -rf "$DIR"/var/cache/apt/archives/*.deb "$DIR"/var/lib/apt/lists/*
    tar -C "$DIR" -c . >"$TAR.tmp" && mv "$TAR.tmp" "$TAR"
    rm -rf "$DIR"
    trap - EXIT INT TERM
fi

if [ "${1:-}" != "--rootfs-only" ] && ! docker image inspect "$IMAGE" >/dev/null 2>&1; then
    echo "docker-base: docker import -> $IMAGE" >&2
    docker import "$TAR" "$IMAGE" >/dev/null
fi
echo "$TAR"
