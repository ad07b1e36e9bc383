#!/usr/bin/python3
"""flotilla-fleet-pki: the DDS Security keys of one fleet, made with openssl (tools/security/README.md).

    make_fleet_pki.py --out DIR --vessels N [--domain D] [--tool NAME]... [--expired NAME]...
                      [--revoked NAME]... [--rogue NAME]... [--rtps-protection NONE|SIGN|ENCRYPT]
                      [--metadata-protection NONE|SIGN|ENCRYPT] [--data-protection NONE|SIGN|ENCRYPT]
                      [--state-metadata-protection NONE|SIGN|ENCRYPT]

Writes into DIR (created; the CA keys are mode 0600):
  identity_ca.pem, identity_ca.key       the identity CA (PKI-DH authentication)
  permissions_ca.pem, permissions_ca.key the permissions CA (signs governance and permissions)
  identity_crl.pem                       the identity CA's revocation list
  governance.xml, governance.p7s         the fleet's protection kinds (security_documents.py)
  NAME/cert.pem, NAME/key.pem            each participant's identity (ECDSA P-256)
  NAME/permissions.xml, .p7s             what NAME may publish and subscribe
  pki.json                               the identities, their subjects, serials and validity
Identities: "plant", "gateway", "vessel_1".."vessel_N", and each --tool NAME (the tools' grants
are in security_documents.TOOL_GRANTS). --expired NAME makes NAME's certificate one that expired
in 2020, --revoked NAME revokes it in the CRL, --rogue NAME has it signed by a CA that is not the
fleet's: the test identities of the refusal tests. --rtps-protection (default NONE),
--data-protection (every topic's; default ENCRYPT), --state-metadata-protection (the state
streams': NavState, SensorState, ActuatorCommand; default NONE) and --metadata-protection (every
other topic's; default ENCRYPT) set the governance's protection kinds (tools/security/README.md
says why; tools/security/protection_cost.py measures them).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import security_documents  # noqa: E402

SUBJECT_ORGANISATION = "Flotilla"
DEFAULT_CONSTANTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "build", "bin",
                                 "fleet_constants.json")
CERT_DAYS = 3650
OPENSSL_CA_CONFIG = """[ ca ]
default_ca = fleet_ca
[ fleet_ca ]
dir = {dir}
database = $dir/index.txt
serial = $dir/serial
crlnumber = $dir/crlnumber
new_certs_dir = $dir/issued
certificate = {cert}
private_key = {key}
default_md = sha256
default_days = {days}
default_crl_days = {days}
policy = any_policy
unique_subject = no
copy_extensions = none
[ any_policy ]
commonName = supplied
organizationName = supplied
[ ca_ext ]
basicConstraints = critical, CA:true
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
[ leaf_ext ]
basicConstraints = critical, CA:false
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
"""


def openssl(*args, cwd=None):
    result = subprocess.run(["openssl", *args], cwd=cwd, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError("openssl " + " ".join(args[:2]) + " failed: " + result.stderr.strip())
    return result.stdout


def subject(name):
    return "/O=" + SUBJECT_ORGANISATION + "/CN=" + name


class CertificateAuthority:
    """A self-signed CA run through `openssl ca` (a database, serials and a CRL) in work/NAME."""

    def __init__(self, work, name, cert, key, expired=()):
        self.expired = set(expired)  # names whose certificates this CA issues already expired
        self.dir = os.path.join(work, name)
        os.makedirs(os.path.join(self.dir, "issued"))
        open(os.path.join(self.dir, "index.txt"), "w").close()
        with open(os.path.join(self.dir, "serial"), "w") as f:
            f.write("1000\n")
        with open(os.path.join(self.dir, "crlnumber"), "w") as f:
            f.write("01\n")
        self.cert, self.key = cert, key
        self.config = os.path.join(self.dir, "openssl.cnf")
        with open(self.config, "w") as f:
            f.write(OPENSSL_CA_CONFIG.format(dir=self.dir, cert=cert, key=key, days=CERT_DAYS))
        new_key(key)
        openssl("req", "-new", "-x509", "-key", key, "-out", cert, "-days", str(CERT_DAYS), "-subj", subject(name),
                "-config", self.config, "-extensions", "ca_ext", "-sha256")

    def issue(self, csr, cert, expired=False):
        dates = ["-startdate", "20200101000000Z", "-enddate", "20200102000000Z"] if expired else ["-days", str(CERT_DAYS)]
        openssl("ca", "-batch", "-config", self.config, "-in", csr, "-out", cert, "-extensions", "leaf_ext", "-notext",
                *dates)

    def revoke(self, cert):
        openssl("ca", "-batch", "-config", self.config, "-revoke", cert)

    def crl(self, path):
        openssl("ca", "-batch", "-config", self.config, "-gencrl", "-out", path)

    def sign_document(self, xml_path, p7s_path):
        openssl("smime", "-sign", "-in", xml_path, "-text", "-out", p7s_path, "-signer", self.cert, "-inkey", self.key)


def new_key(path):
    openssl("ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", path)
    os.chmod(path, 0o600)


def certificate_fields(cert):
    """The subject (RFC 2253, as the permissions grant must name it), serial and validity."""
    text = openssl("x509", "-in", cert, "-noout", "-nameopt", "RFC2253", "-subject", "-serial", "-startdate", "-enddate")
    fields = dict(line.split("=", 1) for line in text.strip().splitlines())
    return {"subject": fields["subject"].strip(), "serial": fields["serial"], "not_before": fields["notBefore"],
            "not_after": fields["notAfter"]}


def identity_names(vessels, tools):
    return ["plant", "gateway"] + ["vessel_%d" % k for k in range(1, vessels + 1)] + list(tools)


def make_identity(out, work, name, issuer, permissions_ca, grant):
    """NAME/{key,cert,permissions}: a key, its certificate from `issuer`, its signed grant."""
    folder = os.path.join(out, name)
    os.makedirs(folder, exist_ok=True)
    key, cert = os.path.join(folder, "key.pem"), os.path.join(folder, "cert.pem")
    new_key(key)
    csr = os.path.join(work, name + ".csr")
    openssl("req", "-new", "-key", key, "-out", csr, "-subj", subject(name))
    issuer.issue(csr, cert, expired=name in issuer.expired)
    fields = certificate_fields(cert)
    xml = os.path.join(folder, "permissions.xml")
    with open(xml, "w") as f:
        f.write(security_documents.permissions_xml(name, fields["subject"], grant))
    permissions_ca.sign_document(xml, os.path.join(folder, "permissions.p7s"))
    return fields


def make_fleet_pki(out, names, vessels, domain, tools=(), expired=(), revoked=(), rogue=(), rtps_protection="NONE",
                   tool_domain=None, metadata_protection="ENCRYPT", data_protection="ENCRYPT",
                   state_metadata_protection="NONE"):
    """Makes the fleet's keys in `out`; returns the summary written to out/pki.json. `names`: the
    topic and partition names (fleet_constants.json's "topics" and "partitions"); the tools'
    identities are for `tool_domain` (default: the fleet's domain); the protection kinds are the
    governance's (security_documents.governance_xml; state_metadata_protection that of the state
    streams' rule)."""
    tool_domain = domain if tool_domain is None else tool_domain
    grants = security_documents.fleet_grants(names, vessels, domain, tool_domain)
    identities = identity_names(vessels, tools)
    for special in list(expired) + list(revoked) + list(rogue):
        if special not in identities:
            raise ValueError("%s is not an identity of this fleet (%s)" % (special, ", ".join(identities)))
    os.makedirs(out, exist_ok=True)
    out = os.path.abspath(out)
    state_topics = security_documents.state_topic_expressions(names)
    summary = {"domain_id": domain, "tool_domain_id": tool_domain, "vessels": vessels, "rtps_protection": rtps_protection,
               "metadata_protection": metadata_protection, "data_protection": data_protection,
               "state_topics": state_topics, "state_metadata_protection": state_metadata_protection, "identities": {}}
    with tempfile.TemporaryDirectory(prefix="flotilla-pki-") as work:
        identity_ca = CertificateAuthority(work, "identity_ca", os.path.join(out, "identity_ca.pem"),
                                           os.path.join(out, "identity_ca.key"), expired)
        permissions_ca = CertificateAuthority(work, "permissions_ca", os.path.join(out, "permissions_ca.pem"),
                                              os.path.join(out, "permissions_ca.key"))
        rogue_ca = CertificateAuthority(work, "rogue_ca", os.path.join(work, "rogue_ca.pem"),
                                        os.path.join(work, "rogue_ca.key"), expired) if rogue else None
        governance = os.path.join(out, "governance.xml")
        with open(governance, "w") as f:
            f.write(security_documents.governance_xml([domain, tool_domain], rtps_protection, metadata_protection,
                                                      data_protection, state_topics, state_metadata_protection))
        permissions_ca.sign_document(governance, os.path.join(out, "governance.p7s"))
        for name in identities:
            issuer = rogue_ca if name in rogue else identity_ca
            entry = make_identity(out, work, name, issuer, permissions_ca, grants[name])
            entry.update(expired=name in expired, revoked=name in revoked, rogue=name in rogue)
            summary["identities"][name] = entry
            if name in revoked:
                identity_ca.revoke(os.path.join(out, name, "cert.pem"))
        identity_ca.crl(os.path.join(out, "identity_crl.pem"))
    with open(os.path.join(out, "pki.json"), "w") as f:
        json.dump(summary, f, indent=2)
    return summary


def main(argv=None):
    parser = argparse.ArgumentParser(prog="make_fleet_pki.py", description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--vessels", type=int, required=True)
    parser.add_argument("--domain", type=int, default=0)
    parser.add_argument("--tool-domain", type=int, help="the tools' domain (default: --domain)")
    parser.add_argument("--tool", action="append", default=[], choices=sorted(security_documents.TOOL_GRANTS))
    parser.add_argument("--expired", action="append", default=[])
    parser.add_argument("--revoked", action="append", default=[])
    parser.add_argument("--rogue", action="append", default=[])
    kinds = list(security_documents.PROTECTION_KINDS)
    parser.add_argument("--rtps-protection", default="NONE", choices=kinds)
    parser.add_argument("--metadata-protection", default="ENCRYPT", choices=kinds,
                        help="the other topics' rule's metadata_protection_kind (default: %(default)s)")
    parser.add_argument("--data-protection", default="ENCRYPT", choices=kinds,
                        help="every topic rule's data_protection_kind (default: %(default)s)")
    parser.add_argument("--state-metadata-protection", default="NONE", choices=kinds,
                        help="the state streams' rule's metadata_protection_kind (default: %(default)s)")
    parser.add_argument("--constants", default=DEFAULT_CONSTANTS,
                        help="fleet_constants.json of the build (default: %(default)s)")
    args = parser.parse_args(argv)
    try:
        with open(args.constants) as f:
            constants = json.load(f)
    except (OSError, ValueError) as e:
        parser.error("cannot read the fleet constants %s (%s); build first (tools/setup.sh)" % (args.constants, e))
    if not 1 <= args.vessels <= constants["max_vessels"] or not 0 <= args.domain <= constants["max_domain_id"]:
        parser.error("--vessels must be 1..%d and --domain 0..%d" % (constants["max_vessels"], constants["max_domain_id"]))
    try:
        summary = make_fleet_pki(args.out, constants, args.vessels, args.domain, args.tool, args.expired, args.revoked, args.rogue,
                                 args.rtps_protection, args.tool_domain, args.metadata_protection, args.data_protection,
                                 args.state_metadata_protection)
    except (RuntimeError, ValueError, OSError) as e:
        print("make_fleet_pki.py: " + str(e), file=sys.stderr)
        return 1
    print("fleet keys: %d identities in %s" % (len(summary["identities"]), os.path.abspath(args.out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
