#!/bin/sh
# test_programs_optarg.sh PROGRAM... — in every program an option's value is
# taken the same way as "--opt=value" and as "--opt value" (getopt_long).
# Each program gets one probe that runs without a server and ends in a
# message only the option's value can produce (the value reached the
# program's logic, not its usage error): both spellings must give the
# expected exit status, that message, and no usage text.
set -u
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
bad=0

# probe NAME: sets OPT VAL STATUS PATTERN, and the other arguments: REST
# before the option, AFTER after it
probe() {
    REST="" AFTER=""
    case $1 in
    fieldsimd) OPT=--server-id VAL=4242 STATUS=0 PATTERN='4242' REST="--print-config --no-dds" ;;
    fieldsim-ctl) OPT=--domain VAL=300 STATUS=3 PATTERN='domain 300' AFTER="list" ;;
    fieldsim-joy) OPT=--mapping VAL=/nonexistent/joy-probe.json STATUS=2 PATTERN='unable to open /nonexistent/joy-probe.json' ;;
    fieldsim-model) OPT=--dt VAL=0.2 STATUS=2 PATTERN='--dt: 0.2 is outside' REST="forwarder simulate" ;;
    fieldsim-latency) OPT=--domain VAL=300 STATUS=2 PATTERN='domain 300' REST="--dds" ;;
    fieldsim-soak) OPT=--port VAL=1 STATUS=2 PATTERN='anchor on 127.0.0.1:1$' REST="--no-dds --duration 1" ;;
    fieldsim-forwarder-track | fieldsim-shovel-cycle) OPT=--domain VAL=300 STATUS=3 PATTERN='domain 300' ;;
    *) return 1 ;;
    esac
}

for p in "$@"; do
    name=$(basename "$p")
    ok=1
    if ! probe "$name"; then
        echo "FAIL: $name has no probe in $0"
        bad=1
        continue
    fi
    for form in joined separate; do
        if [ $form = joined ]; then
            # shellcheck disable=SC2086 # REST is a word list on purpose
            timeout 20 "$p" $REST "$OPT=$VAL" $AFTER >"$T/out" 2>&1 </dev/null
        else
            # shellcheck disable=SC2086
            timeout 20 "$p" $REST "$OPT" "$VAL" $AFTER >"$T/out" 2>&1 </dev/null
        fi
        rc=$?
        if [ $rc -ne "$STATUS" ] || ! grep -q -- "$PATTERN" "$T/out" ||
            grep -q -e '^usage:' -e 'unrecognized option' "$T/out"; then
            echo "FAIL: $name $REST $OPT ($form): status $rc (want $STATUS), want \"$PATTERN\":"
            head -c 300 "$T/out"
            ok=0
        fi
    done
    if [ $ok -eq 1 ]; then
        echo "ok: $name $OPT=$VAL and $OPT $VAL"
    else
        bad=1
    fi
done
exit $bad
