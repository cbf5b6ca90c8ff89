#!/usr/bin/env bash
# Makes a TEST public-key infrastructure for Footfall's DDS Security profile (docs/security.md) in
# OUT_DIR: one CA (identity and permissions CA at once), the signed governance, and for each role
# (client, gateway, planner, warmstart) a certificate, its private key and its signed permissions.
# The keys are unencrypted and made fresh on every run: for tests and trials on one machine only;
# a deployment makes its own CA and keeps its keys elsewhere.
#
#   deploy/security/make_test_pki.sh OUT_DIR
set -euo pipefail

[ $# -eq 1 ] || { echo "usage: $0 OUT_DIR" >&2; exit 2; }
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="$1"
mkdir -p "$out"
cd "$out"
umask 077

# ECDSA P-256: the curve PKI-DH's signatures use (its RSA path needs 2048-bit keys, slower to make).
new_key() { openssl ecparam -name prime256v1 -genkey -noout -out "$1" 2>/dev/null; }

new_key ca.key.pem
openssl req -x509 -new -key ca.key.pem -sha256 -days 3650 -subj "/CN=Footfall test CA" -out ca.cert.pem 2>/dev/null

sign() {  # S/MIME-signed by the CA, as Access-Permissions requires of governance and permissions
  openssl smime -sign -in "$1" -text -out "$2" -signer ca.cert.pem -inkey ca.key.pem
}

sign "$here/governance.xml" governance.p7s

# What each role may publish and subscribe to (topic names without "footfall/"; docs/security.md).
declare -A publish=(
  [client]="plan_request cancel_request"
  [gateway]="job best_plan request_done error warmstart_query gateway_status"
  [planner]="job_result job_progress worker_status error"
  [warmstart]="warmstart_reply"
)
declare -A subscribe=(
  [client]="best_plan request_done error job_result job_progress gateway_status"
  [gateway]="plan_request cancel_request job_result worker_status warmstart_reply gateway_status best_plan request_done"
  [planner]="job request_done"
  [warmstart]="warmstart_query best_plan"
)

topics() { for t in $1; do printf '          <topic>footfall/%s</topic>\n' "$t"; done; }

# One grant: the role's certificate subject, any domain, any partition (tests use one per run).
permissions() {
  local role="$1"
  cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="footfall_$role">
      <subject_name>CN=footfall-$role</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-12-31T23:59:59</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
$(topics "${publish[$role]}")
          </topics>
          <partitions><partition>*</partition></partitions>
        </publish>
        <subscribe>
          <topics>
$(topics "${subscribe[$role]}")
          </topics>
          <partitions><partition>*</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
}

for role in client gateway planner warmstart; do
  new_key "$role.key.pem"
  openssl req -new -key "$role.key.pem" -subj "/CN=footfall-$role" -out "$role.csr" 2>/dev/null
  openssl x509 -req -in "$role.csr" -CA ca.cert.pem -CAkey ca.key.pem -CAcreateserial -sha256 -days 3650 \
    -out "$role.cert.pem" 2>/dev/null
  rm -f "$role.csr"
  permissions "$role" > "$role.permissions.xml"
  sign "$role.permissions.xml" "$role.permissions.p7s"
done
rm -f ca.cert.srl
chmod 0644 ./*.pem ./*.p7s
chmod 0600 ./*.key.pem
echo "test PKI in $out (CA, governance, roles: client gateway planner warmstart)"
