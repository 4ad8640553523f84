#!/bin/sh
# make-certs.sh DIR [DAYS] [--axis NAME]... : a private CA and the certificates of one arcdrive
# installation.
#
#   DIR/ca.pem, ca.key              the CA (keep ca.key offline; only ca.pem is distributed)
#   DIR/router.pem, router.key      the only certificate that may serve: CN=router, EKU
#                                   serverAuth (+ clientAuth, router to router), SAN
#                                   IP:127.0.0.1, DNS:localhost plus $ARCDRIVE_CERT_SAN (e.g.
#                                   "IP:10.77.0.1,DNS:stage-1"): the names clients check
#   DIR/daemon.pem, operator.pem,   client certificates for mutual TLS: EKU clientAuth only and
#   DIR/viewer.pem, twin-NAME.pem   no address or host name, so none of them can act as the
#   (each with its .key)            router; the CN (and the SAN URI arcdrive:identity:NAME) is
#                                   the identity access_control matches (cert_common_names)
#
# One twin identity per axis, twin-<axis> (CN twin-x, twin-y, ...): the router's ACL lets each
# hold, command and answer for its own axis only, so one twin's key cannot fault another axis.
# --axis NAME, once per axis, names them; without it: x and y (the shipped X-Y stage and the
# ACL of router.json5). An axis added here needs its twin rules in router.json5 as well.
#
# EC P-256 keys, SHA-256 signatures; DAYS defaults to 825. Re-running overwrites DIR's files.
set -eu
USAGE="usage: make-certs.sh DIR [DAYS] [--axis NAME]..."
DIR=${1:?$USAGE}
shift
DAYS=825
case ${1:-} in [0-9]*) DAYS=$1; shift ;; esac
AXES=""
while [ $# -gt 0 ]; do
    case $1 in
        --axis)
            NAME=${2:-}
            # an axis name as the keys take it (arcdrive.protocol.keys.AXIS_PATTERN)
            if ! printf '%s' "$NAME" | grep -Eqx '[a-z0-9_-]{1,32}'; then
                echo "make-certs.sh: --axis '$NAME' is not an axis name: 1 to 32 of" \
                     "a-z 0-9 _ -" >&2
                exit 2
            fi
            AXES="$AXES $NAME"
            shift 2 ;;
        *) echo "make-certs.sh: '$1' is not an option; $USAGE" >&2; exit 2 ;;
    esac
done
AXES=${AXES:-" x y"}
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
TWINS=""
for axis in $AXES; do TWINS="$TWINS twin-$axis"; done
for who in daemon operator viewer $TWINS; do
    sign "$who" "basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature
extendedKeyUsage=clientAuth
subjectAltName=URI:arcdrive:identity:$who"
done
rm -f ca.srl
chmod 644 ./*.pem
echo "certificates in $DIR: ca.pem router daemon operator viewer$TWINS (.pem/.key)"
