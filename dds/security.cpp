#include "fjr/dds/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>

#include "fjr/core/names.hpp"
#include "fjr/core/text.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/dds/ssl.hpp"

namespace fjr {

namespace fs = std::filesystem;

using namespace ssl;

// ------------------------------------------------------------------ roles

const std::vector<std::string>& security_roles() {
  static const std::vector<std::string> r = names::strings(names::kSecurityRoles);
  return r;
}

// What each participant creates (lane/node.cpp, the role nodes, lane/lane_client.cpp,
// lane/lane_watch.cpp, launch/distributed_evaluator.cpp; topic names in topics.hpp):
//  every lane node: writes Ack and LaneStatus on its own role's topics, reads EpisodeSpec and
//  Control; plant: writes PlantState and (in real time) EpisodeResult, reads ControlCommand;
//  reference: writes ReferenceSample, reads the controller's Ack; controller: writes
//  ControlCommand, EpisodeResult, TraceChunk, reads PlantState and ReferenceSample; launcher and
//  optimizer (lane clients): write EpisodeSpec and Control, read every role's Ack (observers'
//  included), EpisodeResult and LaneStatus, and TraceChunk.
RoleGrant role_grant(const std::string& role) {
  RoleGrant g;
  // A node publishes its acks and status on its own role's topics (topics.hpp), so that its
  // certificate cannot write as another role: the readers know the writer's role from the topic.
  auto node = [&](std::uint8_t r) {
    g.publish = {topics::ack_of(r), topics::status_of(r)};
    g.subscribe = {topics::spec, topics::control};
  };
  if (role == names::kPlant) {
    node(wire::ROLE_PLANT);
    g.publish.insert(g.publish.end(), {topics::state, topics::result_plant});
    g.subscribe.push_back(topics::command);
  } else if (role == names::kReference) {
    node(wire::ROLE_REFERENCE);
    g.publish.push_back(topics::reference);
    g.subscribe.push_back(topics::ack_controller);  // the controller's progress
  } else if (role == names::kController) {
    node(wire::ROLE_CONTROLLER);
    g.publish.insert(g.publish.end(), {topics::command, topics::result_controller, topics::trace});
    g.subscribe.insert(g.subscribe.end(), {topics::state, topics::reference});
  } else if (role == names::kLauncher || role == names::kOptimizer) {
    g.publish = {topics::spec, topics::control};
    g.subscribe = {topics::ack_plant,
                   topics::ack_reference,
                   topics::ack_controller,
                   topics::ack_observer,
                   topics::result_plant,
                   topics::result_controller,
                   topics::trace,
                   topics::status_plant,
                   topics::status_reference,
                   topics::status_controller};
  } else {
    throw InputError("security role '" + role +
                     "': expected plant, reference, controller, optimizer or launcher");
  }
  return g;
}

std::string security_role_of(const std::string& name) {
  if (name.rfind("fjr-", 0) != 0) return "";
  std::string r = name.substr(4);
  const auto d = r.find('-');
  if (d != std::string::npos) r = r.substr(0, d);
  const auto& all = security_roles();
  return std::find(all.begin(), all.end(), r) != all.end() ? r : "";
}

SecurityFiles security_files(const std::string& dir, const std::string& role) {
  const fs::path d(dir), r = d / role;
  SecurityFiles f;
  f.identity_ca = (d / "identity_ca.pem").string();
  f.permissions_ca = (d / "permissions_ca.pem").string();
  f.governance = (d / "governance.p7s").string();
  f.governance_xml = (d / "governance.xml").string();
  f.identity_ca_key = (d / "private" / "identity_ca.key").string();
  f.permissions_ca_key = (d / "private" / "permissions_ca.key").string();
  f.certificate = (r / "cert.pem").string();
  f.private_key = (r / "key.pem").string();
  f.permissions = (r / "permissions.p7s").string();
  f.permissions_xml = (r / "permissions.xml").string();
  return f;
}

// ------------------------------------------------------------------ checks

void check_security_files(const std::string& dir, const std::string& role) {
  role_grant(role);  // a known role
  const SecurityFiles f = security_files(dir, role);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(dir, "missing (create it with `fjr security init DIR`)");

  Cert id_ca = load_cert(f.identity_ca);
  check_validity(f.identity_ca, id_ca.get());

  Cert cert = load_cert(f.certificate);
  check_validity(f.certificate, cert.get());
  {
    Store st = store_of(id_ca.get());
    std::unique_ptr<X509_STORE_CTX, StoreCtxFree> ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), st.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1)
      fail(f.certificate, std::string("not issued by the identity CA ") + f.identity_ca + " (" +
                              X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) +
                              ")");
  }

  Key key = load_key(f.private_key);
  struct stat sb {};
  if (::stat(f.private_key.c_str(), &sb) == 0 && (sb.st_mode & 077) != 0) {
    std::ostringstream m;
    m << "private key readable by others (mode " << std::oct << (sb.st_mode & 0777)
      << "): chmod 600 it";
    fail(f.private_key, m.str());
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1)
    fail(f.private_key, "does not match the certificate " + f.certificate);

  Cert perm_ca = load_cert(f.permissions_ca);
  check_validity(f.permissions_ca, perm_ca.get());
  smime_verify(f.governance, perm_ca.get(), f.permissions_ca);

  const std::string perm = smime_verify(f.permissions, perm_ca.get(), f.permissions_ca);
  const std::string subject = between(perm, "<subject_name>", "</subject_name>");
  const std::string cert_subject = name_rfc2253(X509_get_subject_name(cert.get()));
  if (subject != cert_subject)
    fail(f.permissions, "grants '" + subject + "', but the certificate " + f.certificate + " is '" +
                            cert_subject + "'");
  // A grant signed before the shared topics were split per role (topics.hpp) lacks its role's
  // own topics: Fast DDS would refuse the first endpoint with nothing but a log line.
  const RoleGrant g = role_grant(role);
  for (const auto* list : {&g.publish, &g.subscribe})
    for (const auto& t : *list)
      if (perm.find("<topic>" + t + "</topic>") == std::string::npos)
        fail(f.permissions, "does not grant the topic " + t +
                                " (signed for an older fjr): re-run `fjr security init " + dir +
                                "` to sign it again");
  bool ok1 = false, ok2 = false;
  const std::string nb = between(perm, "<not_before>", "</not_before>");
  const std::string na = between(perm, "<not_after>", "</not_after>");
  const std::time_t t_nb = parse_local_time(nb, ok1), t_na = parse_local_time(na, ok2);
  if (!ok1 || !ok2) fail(f.permissions, "grant without a readable validity");
  const std::time_t now = std::time(nullptr);
  if (now < t_nb) fail(f.permissions, "grant not valid before " + nb + " (local time)");
  if (now > t_na) fail(f.permissions, "grant expired on " + na + " (local time)");
}

std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir,
                                                                     const std::string& role) {
  check_security_files(dir, role);
  const SecurityFiles f = security_files(fs::absolute(dir).string(), role);
  auto uri = [](const std::string& p) { return "file://" + p; };
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace fjr
