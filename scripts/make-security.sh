#!/usr/bin/env bash
# Generates everything the secured deployment (qos/secure.xml) needs into OUTDIR:
#   ca.pem/ca.key                   a fresh self-signed CA (ECDSA prime256v1), identity and permissions CA at once
#   controlled.pem/.key, master.pem/.key, observer.pem/.key   the participants' certificates, signed by that CA
#                                   (observer: an mmt-master --observe station, which may not write mmt/operator)
#   governance.p7s, permissions.p7s governance and permissions, S/MIME-signed by the CA (openssl smime)
#   controlled.xml, master.xml, observer.xml   qos/secure.xml with this directory and the node's identity filled in
#   endpoints.xml                   a copy of qos/endpoints.xml (the endpoint profiles, loaded beside each of the
#                                   above), so the directory is complete wherever it is deployed
# Usage: scripts/make-security.sh OUTDIR [CA_NAME]   (CA_NAME only changes the CA's common name; another run
# into another directory gives an independent CA whose participants the first CA's participants refuse).
# Keys are written 0600 and must never be committed: generate them where they are used (ctest does, in build/).
# Then: mmt-master --qos OUTDIR/master.xml ...  and  mmt-controlled --qos OUTDIR/controlled.xml ...
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 OUTDIR [CA_NAME]" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$1"
out=$(cd "$1" && pwd)
ca_name=${2:-mmt CA}
days=3650
umask 077
cd "$out"
rm -f ./*.pem ./*.key ./*.p7s ./*.csr ./*.srl ./*.xml

openssl ecparam -name prime256v1 -genkey | openssl pkcs8 -topk8 -nocrypt -out ca.key 2>/dev/null
openssl req -new -x509 -sha256 -key ca.key -out ca.pem -days "$days" -subj "/C=NL/O=mmt/CN=$ca_name"

for node in controlled master observer; do
  openssl ecparam -name prime256v1 -genkey | openssl pkcs8 -topk8 -nocrypt -out "$node.key" 2>/dev/null
  openssl req -new -sha256 -key "$node.key" -out "$node.csr" -subj "/C=NL/O=mmt/CN=mmt-$node"
  openssl x509 -req -sha256 -in "$node.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -out "$node.pem" \
    -days "$days" 2>/dev/null
  rm -f "$node.csr"
done
rm -f ca.srl

# Domains 0..230 (every valid id), no unauthenticated participant, everything encrypted.
cat >governance.xml <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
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

# Each node may publish only what it sends and subscribe only to what it reads (docs/network.md, "DDS topics and QoS");
# anything else is denied.
topics() { local t; for t in "$@"; do printf '          <topic>mmt/%s</topic>\n' "$t"; done; }
grant() {  # NODE "PUBLISHED..." "SUBSCRIBED..."
  local subject; subject=$(openssl x509 -in "$1.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  cat <<EOF
    <grant name="mmt-$1">
      <subject_name>$subject</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish><topics>
$(topics $2)
        </topics></publish>
        <subscribe><topics>
$(topics $3)
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
EOF
}
{
  cat <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
EOF
  grant controlled "scene objects poses ground_truth slave status" "operator status"
  grant master "operator status" "scene objects poses ground_truth slave status"
  grant observer "status" "scene objects poses ground_truth slave status"
  printf '  </permissions>\n</dds>\n'
} >permissions.xml

for f in governance permissions; do
  openssl smime -sign -in "$f.xml" -text -out "$f.p7s" -signer ca.pem -inkey ca.key
done

for node in controlled master observer; do
  sed -e "s|@SECURITY_DIR@|$out|g" -e "s|@IDENTITY@|$node|g" "$root/qos/secure.xml" >"$node.xml"
done
cp "$root/qos/endpoints.xml" endpoints.xml
chmod 0644 ./*.pem ./*.p7s ./*.xml
echo "security files in $out (CA '$ca_name'): --qos $out/master.xml / --qos $out/controlled.xml"
