#!/bin/sh
# make-certs.sh DIR [DAYS] : a private CA and the certificates of one arcdrive installation.
#
#   DIR/ca.pem, ca.key              the CA (keep ca.key offline; only ca.pem is distributed)
#   DIR/router.pem, router.key      the only certificate that may serve: CN=router, EKU
#                                   serverAuth (+ clientAuth, router to router), SAN
#                                   IP:127.0.0.1, DNS:localhost plus $ARCDRIVE_CERT_SAN (e.g.
#                                   "IP:10.77.0.1,DNS:stage-1"): the names clients check
#   DIR/daemon.pem, twin.pem,       client certificates for mutual TLS: EKU clientAuth only and
#   DIR/operator.pem, viewer.pem    no address or host name, so none of them can act as the
#   (each with its .key)            router; the CN (and the SAN URI arcdrive:identity:NAME) is
#                                   the identity access_control matches (cert_common_names)
#
# EC P-256 keys, SHA-256 signatures; DAYS defaults to 825. Re-running overwrites DIR's files.
set -eu
DIR=${1:?usage: make-certs.sh DIR [DAYS]}
DAYS=${2:-825}
SAN="IP:127.0.0.1,DNS:localhost${ARCDRIVE_CERT_SAN:+,$ARCDRIVE_CERT_SAN}"
mkdir -p "$DIR"
umask 077
cd "$DIR"

key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1.key" 2>/dev/null; }

key ca
openssl req -x509 -new -key ca.key -sha256 -days "$DAYS" -subj "/CN=arcdrive CA" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
    -out ca.pem

# sign NAME EXTENSIONS : NAME.key, a CSR with CN=NAME, signed by the CA into NAME.pem
sign() {
    key "$1"
    openssl req -new -key "$1.key" -subj "/CN=$1" -out "$1.csr"
    printf '%s\n' "$2" > "$1.ext"
    openssl x509 -req -in "$1.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -sha256 \
        -days "$DAYS" -extfile "$1.ext" -out "$1.pem" 2>/dev/null
    rm -f "$1.csr" "$1.ext"
}

# Roles. The router's certificate serves (serverAuth; clientAuth too, for router-to-router
# links) under the names clients dial. A client certificate proves an identity and nothing
# else: clientAuth only, and a SAN that is no host name or address, so a TLS client refuses
# it as a server twice over (wrong purpose, name mismatch) and a router started on a viewer's
# key pair is refused by every daemon, twin and client.
sign router "basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature
extendedKeyUsage=serverAuth,clientAuth
subjectAltName=$SAN"
for who in daemon twin operator viewer; do
    sign "$who" "basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature
extendedKeyUsage=clientAuth
subjectAltName=URI:arcdrive:identity:$who"
done
rm -f ca.srl
chmod 644 ./*.pem
echo "certificates in $DIR: ca.pem router daemon twin operator viewer (.pem/.key)"
