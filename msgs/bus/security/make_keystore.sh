#!/usr/bin/env bash
# Makes a DDS Security keystore for the Zulu ROS 2 bus (cargo feature `dds-security` of
# zulu_bus; docs/security.md), with openssl only, in the SROS2 layout:
#
#   <keystore>/ca.cert.pem, ca.key.pem          the keystore's CA (identity and permissions)
#   <keystore>/governance.xml, governance.p7s   the domain rules, signed by the CA
#   <keystore>/enclaves/zulu/<node>/            one enclave per node, what the node loads:
#       identity_ca.cert.pem permissions_ca.cert.pem governance.p7s   (the CA's, shared)
#       cert.pem key.pem                        its identity (CN=zulu_<node>), key mode 600
#       permissions.xml permissions.p7s         what it may publish and subscribe, signed
#
# Usage: make_keystore.sh <keystore dir> [node ...]     (default nodes: plant fsw)
#
# Governance: every domain 0..232; no unauthenticated participant joins; discovery,
# liveliness and every RTPS message encrypted with origin authentication; every topic with
# read and write access control, data encrypted. Permissions: a node may subscribe to every
# topic and publish every topic but the other bus peer's (the plant may not publish
# /zulu/actuator_command, /zulu/fsw_telemetry, /zulu/fsw/health; the FSW not
# /zulu/sensor_frame, /zulu/plant_truth, /zulu/plant/health); nobody but a node named
# ground_station may publish /zulu/ground_command. Any other node name gets publish-only
# "deny" on the bus topics and may watch.
#
# The CA key stays in the keystore directory: whoever holds it can mint identities. Keep the
# keystore where only the flight's user can read it (it is made mode 700). Private keys are
# not password-protected: RustDDS 0.15 cannot read an encrypted identity key.
set -euo pipefail

if [[ $# -lt 1 ]]; then
  sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//' >&2
  exit 2
fi
ks="$1"
shift
nodes=("$@")
((${#nodes[@]})) || nodes=(plant fsw)
command -v openssl >/dev/null || { echo "make_keystore: openssl is needed" >&2; exit 1; }

mkdir -p "$ks"
chmod 700 "$ks"
cd "$ks"
days=3650
subj_o="/O=Zulu flight keystore"

if [[ ! -f ca.cert.pem ]]; then
  openssl ecparam -name prime256v1 -out ec_parameters.pem
  openssl req -x509 -newkey param:ec_parameters.pem -nodes -keyout ca.key.pem \
    -out ca.cert.pem -days "$days" -subj "$subj_o/CN=zulu_keystore_ca" 2>/dev/null
  chmod 600 ca.key.pem
fi

cat >governance.xml <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
  xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
openssl smime -sign -in governance.xml -text -out governance.p7s \
  -signer ca.cert.pem -inkey ca.key.pem

plant_topics=(rt/zulu/sensor_frame rt/zulu/plant_truth rt/zulu/plant/health)
fsw_topics=(rt/zulu/actuator_command rt/zulu/fsw_telemetry rt/zulu/fsw/health)
topics_xml() { for t in "$@"; do printf '<topic>%s</topic>' "$t"; done; }

for node in "${nodes[@]}"; do
  [[ "$node" =~ ^[A-Za-z][A-Za-z0-9_]*$ ]] || { echo "make_keystore: bad node name '$node'" >&2; exit 2; }
  dir="enclaves/zulu/$node"
  mkdir -p "$dir"
  cp ca.cert.pem "$dir/identity_ca.cert.pem"
  cp ca.cert.pem "$dir/permissions_ca.cert.pem"
  cp governance.p7s "$dir/"
  openssl req -newkey param:ec_parameters.pem -nodes -keyout "$dir/key.pem" \
    -out "$dir/req.pem" -subj "$subj_o/CN=zulu_$node" 2>/dev/null
  chmod 600 "$dir/key.pem"
  openssl x509 -req -days "$days" -in "$dir/req.pem" -CA ca.cert.pem -CAkey ca.key.pem \
    -out "$dir/cert.pem" -set_serial "0x$(openssl rand -hex 8)" 2>/dev/null
  rm "$dir/req.pem"
  # The subject exactly as openssl prints it (RFC 2253 order), as the permissions match it.
  subject=$(openssl x509 -in "$dir/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  case "$node" in
    plant) denied=("${fsw_topics[@]}" rt/zulu/ground_command) ;;
    fsw) denied=("${plant_topics[@]}" rt/zulu/ground_command) ;;
    ground_station) denied=("${plant_topics[@]}" "${fsw_topics[@]}") ;;
    *) denied=("${plant_topics[@]}" "${fsw_topics[@]}" rt/zulu/ground_command) ;;
  esac
  cat >"$dir/permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
  xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="/zulu/$node">
      <subject_name>$subject</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2100-01-01T00:00:00</not_after></validity>
      <deny_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics>$(topics_xml "${denied[@]}")</topics></publish>
      </deny_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  openssl smime -sign -in "$dir/permissions.xml" -text -out "$dir/permissions.p7s" \
    -signer ca.cert.pem -inkey ca.key.pem
  echo "make_keystore: enclave $ks/$dir ($subject)" >&2
done
