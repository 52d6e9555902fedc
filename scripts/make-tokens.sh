#!/bin/sh
# make-tokens.sh — a gateway tokens file with fresh random tokens, one per
# ROLE:NAME given (role observer, operator or admin), for "tokens_file".
#
#   scripts/make-tokens.sh FILE admin:instructor operator:station-1 observer:wall
#
# Each token is 24 random bytes in hex (48 characters, well above the
# gateway's minimum length). FILE is created readable by its owner only;
# hand each station its own token, and keep FILE out of version control.
set -eu
[ $# -ge 2 ] || { echo "usage: $0 FILE ROLE:NAME..." >&2; exit 2; }
file=$1
shift
umask 077
{
    echo "["
    sep=" "
    for rn in "$@"; do
        role=${rn%%:*}
        name=${rn#*:}
        case $role in observer | operator | admin) ;; *)
            echo "$0: role must be observer, operator or admin: $rn" >&2
            exit 2
            ;;
        esac
        case $name in *[!A-Za-z0-9_.-]*)
            echo "$0: a name is letters, digits, _ . - only: $name" >&2
            exit 2
            ;;
        esac
        printf '%s{"token": "%s", "role": "%s", "name": "%s"}\n' "$sep" \
            "$(openssl rand -hex 24)" "$role" "$name"
        sep=","
    done
    echo "]"
} >"$file.tmp"
mv "$file.tmp" "$file"
echo "wrote $# token(s) to $file"
