#pragma once
// `fjr security init DIR` (docs/security.md): two CAs, one identity and one permissions document
// per role, the governance document, all S/MIME-signed, in the layout of fjr/dds/security.hpp.
// The tests make their security folders with it too.
#include <ostream>
#include <string>
#include <vector>

#include "fjr/dds/security.hpp"

namespace fjr {

struct SecurityInitOptions {
  std::string dir;
  std::vector<std::string> roles = security_roles();
  int lanes = 0;  // > 0: partitions of lanes 0..lanes-1 only; 0: any lane (pattern fjr.*)
  int days = 365;
  bool force = false;  // replace existing keys (and everything signed with them)
  // Validity start offset from now, in seconds (tests: a negative window issues expired files).
  long long not_before_offset_s = -60;
};
// Creates (or completes) DIR; prints one line per file to `log`. Throws InputError / SecurityError.
void security_init(const SecurityInitOptions& o, std::ostream& log);

// Issues a certificate for subject CN=`cn` signed by the CA in (ca_cert, ca_key), valid from
// now + not_before_s to now + not_after_s, with a new EC P-256 key written to key_out (0600).
void issue_certificate(const std::string& ca_cert, const std::string& ca_key, const std::string& cn,
                       const std::string& cert_out, const std::string& key_out,
                       long long not_before_s, long long not_after_s);

}  // namespace fjr
