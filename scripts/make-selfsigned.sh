#!/bin/sh
# make-selfsigned.sh — a self-signed TLS certificate for trying the gateway's
# https/wss out (a browser warns about it; use a certificate from your own CA
# for anything else). openssl only.
#
#   scripts/make-selfsigned.sh [DIR] [NAME...]
#
# Writes DIR/cert.pem and DIR/key.pem (DIR defaults to ./tls; the key is
# readable by its owner only). The certificate is valid for 30 days for
# localhost, 127.0.0.1, ::1 and each NAME (a host name or an IP address),
# e.g. the name the stations use to reach the gateway. Point the gateway's
# "tls" at them: {"cert": "DIR/cert.pem", "key": "DIR/key.pem"}.
set -eu
dir=${1:-tls}
[ $# -gt 0 ] && shift
san="DNS:localhost,IP:127.0.0.1,IP:::1"
cn=localhost
for n in "$@"; do
    case $n in
    *:* | *[!0-9.]*) san="$san,DNS:$n" ;; # IPv6 handled below
    *) san="$san,IP:$n" ;;                # dotted digits: IPv4
    esac
    case $n in *:*) san="${san%,DNS:$n},IP:$n" ;; esac
    [ "$cn" = localhost ] && cn=$n
done
mkdir -p "$dir"
umask 077
openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 30 \
    -subj "/CN=$cn" -addext "subjectAltName=$san" \
    -keyout "$dir/key.pem" -out "$dir/cert.pem" 2>/dev/null
chmod 644 "$dir/cert.pem"
echo "wrote $dir/cert.pem and $dir/key.pem (self-signed, 30 days, $san)"
