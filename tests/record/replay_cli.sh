#!/bin/sh
# replay_cli.sh RECORD_SAMPLE FIELDSIM_MODEL WORKDIR — record the scripted
# session, then `fieldsim-model replay --check` must reproduce both
# instances bit for bit (exit 0) and refuse an instance not in the file.
set -eu
mkdir -p "$3"
rm -f "$3"/session.*
"$1" "$3"
out=$("$2" replay "$3/session.mcap" --check)
echo "$out"
n=$(echo "$out" | grep -c "bit-identical")
[ "$n" -eq 2 ] || { echo "expected 2 instances reproduced, got $n"; exit 1; }
# every recorded state matched: "N states, N bit-identical"
echo "$out" | awk '{ for (i = 1; i < NF; i++) if ($(i+1) ~ /^states,?$/) s = $i;
                     for (i = 1; i < NF; i++) if ($(i+1) ~ /^bit-identical/) b = $i;
                     if (s != b || s == 0) { print "mismatch: " $0; bad = 1 } }
                   END { exit bad }'
if "$2" replay "$3/session.mcap" --instance 999 --check 2>/dev/null; then
    echo "an instance not in the file must be refused"; exit 1
fi
echo "replay_cli: ok"
