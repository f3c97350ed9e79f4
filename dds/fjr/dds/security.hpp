#pragma once
// DDS-Security for fjr: the roles and their grants, the checks a secured participant runs on
// its files before it joins, and the participant properties that turn Fast DDS's builtin
// plugins on (PKI-DH, Access-Permissions, AES-GCM-GMAC). OpenSSL's C API, no child process.
// The files are made by `fjr security init` (apps/fjr/apps/security_init.hpp).
//
// Layout of a security directory DIR:
//   identity_ca.pem  permissions_ca.pem  governance.xml  governance.p7s      (public, shared)
//   private/identity_ca.key  private/permissions_ca.key                     (never copied)
//   <role>/cert.pem  <role>/key.pem  <role>/permissions.xml  <role>/permissions.p7s
#include <ctime>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "fjr/core/input_error.hpp"

namespace fjr {

// One line naming the file and what is wrong with it (exit code 2, like any bad input).
class SecurityError : public InputError {
 public:
  SecurityError(const std::string& file, const std::string& what)
      : InputError("security file " + file + ": " + what) {}
};

// plant, reference, controller, optimizer, launcher.
const std::vector<std::string>& security_roles();

// The topics a role's permissions grant: exactly what its participant creates.
struct RoleGrant {
  std::vector<std::string> publish, subscribe;
};
RoleGrant role_grant(const std::string& role);  // throws InputError for an unknown role

// The role a participant acts as, from its name: "fjr-plant-lane0" -> plant,
// "fjr-launcher-lane3" -> launcher, "fjr-optimizer" -> optimizer. Empty if none.
std::string security_role_of(const std::string& participant_name);

struct SecurityFiles {
  std::string identity_ca, permissions_ca, governance;  // shared
  std::string certificate, private_key, permissions;    // the role's
  std::string identity_ca_key, permissions_ca_key;      // init only
  std::string governance_xml, permissions_xml;          // the signed documents' source
};
SecurityFiles security_files(const std::string& dir, const std::string& role);

// Every check Fast DDS would make (and then only log): each file exists, is readable and
// parses; certificates are within their validity and issued by the identity CA; the key
// matches the certificate and is readable only by its owner; governance and permissions
// verify against the permissions CA (S/MIME), the grant names the certificate's subject and
// is within its validity. Throws SecurityError naming the first bad file.
void check_security_files(const std::string& dir, const std::string& role);

// The participant properties for `role` (file:// URIs into DIR). Checks the files first.
std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir,
                                                                     const std::string& role);

}  // namespace fjr
