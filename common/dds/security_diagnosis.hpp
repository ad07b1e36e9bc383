// Why DDS Security refused a participant's own identity, in words: the same check that Fast DDS's
// PKI-DH plugin makes at join (X509 verification of the participant's certificate against the
// fleet's identity CA, with the CRL), run only after Fast DDS has refused, to name the reason
// (expired, revoked, not signed by the fleet's CA) in the process's log.
#pragma once

#include <string>

namespace flotilla::dds {

// "" when the certificate of `identity` in the key folder `dir` verifies, else the reason.
std::string diagnose_identity(const std::string& dir, const std::string& identity);

}  // namespace flotilla::dds
