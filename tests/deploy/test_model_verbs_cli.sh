#!/bin/sh
# test_model_verbs_cli.sh FIELDSIM-MODEL — every verb of every machine of
# fieldsim-model parses its options with getopt_long's conventions:
#   - VERB --help (and -h): usage on stdout, nothing on stderr, status 0;
#   - an unknown option, a stray operand, a flag given a value, a missing
#     value: status 2, one line on stderr naming the problem, nothing on stdout;
#   - a valued option as "--opt=V", "--opt V" (and a short one as "-T V",
#     "-TV") reaches the verb's logic: an out-of-range V gives the verb's
#     range message naming the option, never a usage error.
set -u
BIN=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# usage_error DESC PATTERN ARGS...: status 2, one stderr line matching, empty stdout
usage_error() {
    desc=$1 pat=$2
    shift 2
    timeout 20 "$BIN" "$@" >"$T/out" 2>"$T/err" </dev/null
    rc=$?
    if [ $rc -ne 2 ] || [ -s "$T/out" ] || [ "$(wc -l <"$T/err")" -ne 1 ] ||
        ! grep -q -- "$pat" "$T/err"; then
        fail "$desc: status $rc (want 2), stderr: $(head -c 200 "$T/err"), stdout: $(head -c 80 "$T/out")"
    fi
}

# The verbs, and for each one option with a value out of its range and the
# range message that value must produce ("-" when the verb has no numeric
# option of its own).
while read -r machine verb opt val msg; do
    [ -z "$machine" ] && continue
    for h in --help -h; do
        timeout 20 "$BIN" "$machine" "$verb" $h >"$T/out" 2>"$T/err" </dev/null
        rc=$?
        if [ $rc -ne 0 ] || ! grep -q "^usage: fieldsim-model $machine" "$T/out" || [ -s "$T/err" ]; then
            fail "$machine $verb $h: status $rc, stdout: $(head -c 80 "$T/out"), stderr: $(head -c 200 "$T/err")"
        fi
    done
    usage_error "$machine $verb --no-such-option" "unknown option '--no-such-option'" \
        "$machine" "$verb" --no-such-option
    usage_error "$machine $verb stray operand" "unexpected argument 'stray'" "$machine" "$verb" stray
    usage_error "$machine $verb --help=1" "no value is taken by option '--help'" \
        "$machine" "$verb" --help=1
    [ "$opt" = - ] && { echo "ok: $machine $verb"; continue; }
    usage_error "$machine $verb $opt (no value)" "a value is missing for option '$opt'" \
        "$machine" "$verb" "$opt"
    case $opt in
    --*) forms="joined separate" ;;
    *) forms="separate attached" ;;
    esac
    for form in $forms; do
        case $form in
        joined) set -- "$opt=$val" ;;
        separate) set -- "$opt" "$val" ;;
        attached) set -- "$opt$val" ;;
        esac
        timeout 20 "$BIN" "$machine" "$verb" "$@" >"$T/out" 2>"$T/err" </dev/null
        rc=$?
        if [ $rc -ne 2 ] || ! grep -q -- "$opt: $msg" "$T/err" || grep -q "try --help" "$T/err"; then
            fail "$machine $verb $* ($form): status $rc, stderr: $(head -c 200 "$T/err")"
        fi
    done
    echo "ok: $machine $verb ($opt: $forms)"
done <<'VERBS'
forwarder simulate --dt 0.5 0.5 is outside
forwarder simulate -T -1 -1 is outside
forwarder inverse-dynamics - - -
forwarder profile --samples 1 1 is outside
forwarder size-valves --tree-kg -3 -3 is outside
forwarder export-urdf --load-kg -1 -1 is outside
forwarder bench --repeats 0 0 is outside
forwarder demo -T 0 0 is outside
forwarder demo --dt 1 1 is outside
forwarder bogie --d1 11 11 is outside
shovel simulate --rate 0 0 is outside
shovel simulate -T -2 -2 is outside
shovel inverse-dynamics - - -
shovel export-urdf - - -
shovel bench --config 9 9 is outside
shovel cycle --cycles 0 0 is outside
shovel identify --na 99 99 is outside
shovel spectrum --lag 0 0 is outside
VERBS

# The options every verb of a machine accepts are one table: --variant
# reaches the parameter logic in each verb.
for verb in simulate inverse-dynamics profile size-valves export-urdf bench demo bogie; do
    usage_error "forwarder $verb --variant=7dof" "variant 7dof: unknown value" forwarder "$verb" --variant=7dof
done
for verb in simulate inverse-dynamics export-urdf bench cycle; do
    usage_error "shovel $verb --motors magic" "motors magic: unknown value" shovel "$verb" --motors magic
done
[ $fails -eq 0 ] && echo "all verbs parse with getopt_long's conventions"
exit $((fails > 0))
