#!/bin/sh
# make-pki.sh — a DDS Security PKI for a fieldsim domain, with openssl only:
#   ca.pem / ca.key               the CA (identity CA and permissions CA)
#   <name>.pem / <name>.key       one identity per participant name
#   governance.xml / .p7s         domain rules: authenticated participants only,
#                                 everything encrypted, access control on every topic
#   permissions.xml / .p7s        one grant per identity, by role
# The .p7s files are S/MIME signed by the CA ("openssl smime -sign -text":
# Cyclone DDS refuses a document signed without -text, "no content type").
#
#   scripts/make-pki.sh [-d DIR] [-D MIN-MAX] [-c CA_NAME] [NAME:ROLE ...]
#     -d DIR      output directory (default ./pki); made if missing
#     -D MIN-MAX  DDS domain ids the documents cover (default 0-230, the most Cyclone accepts)
#     -c NAME     CA common name (default "fieldsim CA"): two runs with
#                 different directories make two CAs that do not trust each other
#     NAME:ROLE   identities; ROLE is server, admin, operator or observer
#                 (default: server:server gateway:admin controller:admin
#                 operator:operator observer:observer)
#
# Roles (docs/dds.md, "DDS Security"):
#   observer  reads state, the directory (InstanceInfo, ServerInfo) and replies
#   operator  also writes commands and requests in the operator partition
#             (the server lets an operator ping, take and release a lease,
#             and step an instance it holds)
#   admin     also writes requests in the admin partition (every request)
#   server    a fieldsimd: writes state, replies and the directory, reads
#             commands and requests in every partition; and an admin client
#             (the gateway inside fieldsimd drives the domain's other servers)
#
# Identities are valid for 10 years; the documents from yesterday for 10
# years. Keys are ECDSA P-256 (prime256v1), which Cyclone's plugins accept.
set -eu

dir=./pki
domains=0-230
ca_name="fieldsim CA"
while getopts d:D:c:h opt; do
    case $opt in
    d) dir=$OPTARG ;;
    D) domains=$OPTARG ;;
    c) ca_name=$OPTARG ;;
    *) sed -n '2,30p' "$0"; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -gt 0 ] || set -- server:server gateway:admin controller:admin operator:operator \
    observer:observer
dmin=${domains%-*}
dmax=${domains#*-}
case "$dmin$dmax" in
*[!0-9]*|'') echo "make-pki.sh: -D wants MIN-MAX, got $domains" >&2; exit 2 ;;
esac

command -v openssl >/dev/null || { echo "make-pki.sh: openssl is not installed" >&2; exit 1; }
mkdir -p "$dir"
umask 077

# ---- the CA ------------------------------------------------------------------
if [ ! -f "$dir/ca.pem" ]; then
    openssl ecparam -name prime256v1 -genkey -noout -out "$dir/ca.key"
    openssl req -x509 -new -key "$dir/ca.key" -sha256 -days 3650 -subj "/CN=$ca_name" \
        -out "$dir/ca.pem"
fi

# ---- identities ------------------------------------------------------------------
subject() { echo "CN=fieldsim-$1"; }

for spec in "$@"; do
    name=${spec%%:*}
    role=${spec#*:}
    case $role in server|admin|operator|observer) ;; *)
        echo "make-pki.sh: $spec: role must be server, admin, operator or observer" >&2
        exit 2 ;;
    esac
    case $name in *[!A-Za-z0-9_.-]*|'')
        echo "make-pki.sh: $spec: names are letters, digits, '_', '.', '-'" >&2; exit 2 ;;
    esac
    openssl ecparam -name prime256v1 -genkey -noout -out "$dir/$name.key"
    openssl req -new -key "$dir/$name.key" -subj "/CN=fieldsim-$name" -out "$dir/$name.csr"
    openssl x509 -req -in "$dir/$name.csr" -CA "$dir/ca.pem" -CAkey "$dir/ca.key" \
        -CAcreateserial -days 3650 -sha256 -out "$dir/$name.pem" 2>/dev/null
    rm -f "$dir/$name.csr"
done

# ---- governance --------------------------------------------------------------------
domains_xml="<domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>"
cat >"$dir/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- fieldsim DDS Security governance (scripts/make-pki.sh): only
     authenticated participants join; discovery, liveliness and every topic's
     metadata and data are encrypted; every reader and writer is checked
     against the permissions document. -->
<dds>
  <domain_access_rules>
    <domain_rule>
      $domains_xml
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF

# ---- permissions -------------------------------------------------------------------
topics() { for t in "$@"; do printf '<topic>%s</topic>' "$t"; done; }
state_topics="fieldsim_ForwarderState fieldsim_ShovelState"
command_topics="fieldsim_ForwarderCommand fieldsim_ShovelCommand"
directory_topics="fieldsim_InstanceInfo fieldsim_ServerInfo"
# Every rule names its partitions: a rule without <partitions> covers only
# the default partition, and Cyclone refuses a reader in a named one.
any_partition="<partitions><partition>*</partition></partitions>"

rule() { # publish|subscribe partitions topics...
    kind=$1 parts=$2
    shift 2
    printf '        <%s><topics>%s</topics>%s</%s>\n' "$kind" "$(topics "$@")" "$parts" "$kind"
}

grant() { # name role
    name=$1 role=$2
    printf '    <grant name="%s">\n      <subject_name>%s</subject_name>\n' "$name" \
        "$(subject "$name")"
    printf '      <validity><not_before>%s</not_before><not_after>%s</not_after></validity>\n' \
        "$not_before" "$not_after"
    printf '      <allow_rule>\n        %s\n' "$domains_xml"
    if [ "$role" = server ]; then
        # shellcheck disable=SC2086
        rule publish "$any_partition" $state_topics fieldsim_Reply $directory_topics
        # shellcheck disable=SC2086
        rule subscribe "$any_partition" $command_topics fieldsim_Request
    fi
    # every role reads; a server is also an admin client (the gateway inside
    # fieldsimd drives the domain's other servers)
    # shellcheck disable=SC2086
    rule subscribe "$any_partition" $state_topics fieldsim_Reply $directory_topics
    if [ "$role" != observer ]; then
        # shellcheck disable=SC2086
        rule publish "$any_partition" $command_topics
        rule publish "<partitions><partition>fieldsim.operator</partition></partitions>" \
            fieldsim_Request
    fi
    if [ "$role" = admin ] || [ "$role" = server ]; then
        rule publish "<partitions><partition>fieldsim.admin</partition></partitions>" \
            fieldsim_Request
    fi
    printf '      </allow_rule>\n      <default>DENY</default>\n    </grant>\n'
}

not_before=$(date -u -d yesterday +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d '+10 years' +%Y-%m-%dT%H:%M:%S)
{
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo '<!-- fieldsim DDS Security permissions (scripts/make-pki.sh), one grant per identity -->'
    echo '<dds>'
    echo '  <permissions>'
    # every identity in the directory keeps its grant when the script adds more
    for spec in "$@"; do
        echo "${spec%%:*} ${spec#*:}" >>"$dir/roles"
    done
    sort -u -k1,1 "$dir/roles" -o "$dir/roles"
    while read -r name role; do grant "$name" "$role"; done <"$dir/roles"
    echo '  </permissions>'
    echo '</dds>'
} >"$dir/permissions.xml.new"
mv "$dir/permissions.xml.new" "$dir/permissions.xml"

for doc in governance permissions; do
    openssl smime -sign -text -in "$dir/$doc.xml" -signer "$dir/ca.pem" -inkey "$dir/ca.key" \
        -out "$dir/$doc.p7s"
done
chmod 0644 "$dir"/*.pem "$dir"/*.xml "$dir"/*.p7s
echo "make-pki.sh: PKI in $dir ($(wc -l <"$dir/roles") identities, domains $dmin-$dmax)"
