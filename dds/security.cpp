#include "fjr/dds/security.hpp"

#include <fcntl.h>
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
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

namespace fjr {

namespace fs = std::filesystem;

namespace {

// ------------------------------------------------------------------ OpenSSL ownership helpers
struct BioFree {
  void operator()(BIO* b) const { BIO_free_all(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct StoreFree {
  void operator()(X509_STORE* s) const { X509_STORE_free(s); }
};
struct StoreCtxFree {
  void operator()(X509_STORE_CTX* s) const { X509_STORE_CTX_free(s); }
};
struct P7Free {
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
using Bio = std::unique_ptr<BIO, BioFree>;
using Cert = std::unique_ptr<X509, X509Free>;
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;
using Store = std::unique_ptr<X509_STORE, StoreFree>;

// The last OpenSSL error as text (and the queue cleared).
std::string ssl_error() {
  unsigned long e = 0, last = 0;
  while ((e = ERR_get_error()) != 0) last = e;
  if (last == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(last, buf, sizeof buf);
  return buf;
}

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  ERR_clear_error();
  throw SecurityError(file, what);
}

std::string read_text(const std::string& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file, "missing");
  if (!fs::is_regular_file(file, ec)) fail(file, "not a regular file");
  std::ifstream f(file, std::ios::binary);
  if (!f) fail(file, std::string("unreadable (") + std::strerror(errno) + ")");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Bio mem_bio(const std::string& text) {
  return Bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
}

Cert load_cert(const std::string& file) {
  const std::string text = read_text(file);
  Bio b = mem_bio(text);
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) fail(file, "not a PEM certificate (" + ssl_error() + ")");
  return c;
}

Key load_key(const std::string& file) {
  const std::string text = read_text(file);
  Bio b = mem_bio(text);
  Key k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) fail(file, "not a PEM private key without passphrase (" + ssl_error() + ")");
  return k;
}

std::string asn1_time_text(const ASN1_TIME* t) {
  Bio b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  char* p = nullptr;
  const long n = BIO_get_mem_data(b.get(), &p);
  return std::string(p, static_cast<std::size_t>(n));
}

std::string name_rfc2253(const X509_NAME* n) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), n, 0, XN_FLAG_RFC2253);
  char* p = nullptr;
  const long len = BIO_get_mem_data(b.get(), &p);
  return std::string(p, static_cast<std::size_t>(len));
}

// A certificate within its validity, else SecurityError naming `file`.
void check_validity(const std::string& file, X509* c) {
  if (X509_cmp_current_time(X509_get0_notBefore(c)) >= 0)
    fail(file, "certificate not valid before " + asn1_time_text(X509_get0_notBefore(c)));
  if (X509_cmp_current_time(X509_get0_notAfter(c)) <= 0)
    fail(file, "certificate expired on " + asn1_time_text(X509_get0_notAfter(c)));
}

Store store_of(X509* ca) {
  Store s(X509_STORE_new());
  X509_STORE_add_cert(s.get(), ca);
  return s;
}

// ------------------------------------------------------------------ writing files

// Writes `text` to `file` with `mode` (set explicitly, whatever the umask), replacing it.
void write_file(const std::string& file, const std::string& text, mode_t mode) {
  const std::string tmp = file + ".tmp";
  ::unlink(tmp.c_str());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) fail(tmp, std::string("cannot create (") + std::strerror(errno) + ")");
  bool ok = ::fchmod(fd, mode) == 0;
  std::size_t off = 0;
  while (ok && off < text.size()) {
    const ssize_t n = ::write(fd, text.data() + off, text.size() - off);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) off += static_cast<std::size_t>(n);
  }
  ok = ::fsync(fd) == 0 && ok;
  ok = ::close(fd) == 0 && ok;
  if (!ok || ::rename(tmp.c_str(), file.c_str()) != 0) {
    ::unlink(tmp.c_str());
    fail(file, std::string("cannot write (") + std::strerror(errno) + ")");
  }
}

std::string bio_text(BIO* b) {
  char* p = nullptr;
  const long n = BIO_get_mem_data(b, &p);
  return std::string(p, static_cast<std::size_t>(n));
}

std::string pem_of(X509* c) {
  Bio b(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(b.get(), c);
  return bio_text(b.get());
}

std::string pem_of(EVP_PKEY* k) {
  Bio b(BIO_new(BIO_s_mem()));
  PEM_write_bio_PrivateKey(b.get(), k, nullptr, nullptr, 0, nullptr, nullptr);
  return bio_text(b.get());
}

// A new EC key on the NIST P-256 curve (prime256v1), the curve PKI-DH signs with.
Key new_key(const std::string& file) {
  Key k(EVP_PKEY_Q_keygen(nullptr, nullptr, "EC", "P-256"));
  if (!k) fail(file, "cannot generate an EC P-256 key (" + ssl_error() + ")");
  return k;
}

void add_ext(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* e = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (!e) throw std::runtime_error("OpenSSL extension " + std::string(value) + ": " + ssl_error());
  X509_add_ext(cert, e, -1);
  X509_EXTENSION_free(e);
}

// A certificate for subject O=fjr, CN=cn with public key `key`, signed by (issuer, issuer_key)
// or self-signed (issuer null): a CA (basicConstraints CA:TRUE, may sign certificates and
// S/MIME documents) or an end entity (digital signatures and key agreement).
Cert make_cert(const std::string& cn, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, bool ca,
               long long not_before_s, long long not_after_s) {
  Cert c(X509_new());
  X509_set_version(c.get(), 2);  // v3
  unsigned char serial[16];
  RAND_bytes(serial, sizeof serial);
  serial[0] &= 0x7f;  // positive
  BIGNUM* bn = BN_bin2bn(serial, sizeof serial, nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(c.get()));
  BN_free(bn);
  X509_gmtime_adj(X509_getm_notBefore(c.get()), static_cast<long>(not_before_s));
  X509_gmtime_adj(X509_getm_notAfter(c.get()), static_cast<long>(not_after_s));
  X509_NAME* n = X509_get_subject_name(c.get());
  X509_NAME_add_entry_by_txt(n, "O", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("fjr"),
                             -1, -1, 0);
  X509_NAME_add_entry_by_txt(n, "CN", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0);
  X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : n);
  X509_set_pubkey(c.get(), key);
  X509* iss = issuer ? issuer : c.get();
  if (ca) {
    add_ext(c.get(), iss, NID_basic_constraints, "critical,CA:TRUE");
    add_ext(c.get(), iss, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_ext(c.get(), iss, NID_basic_constraints, "critical,CA:FALSE");
    add_ext(c.get(), iss, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  add_ext(c.get(), iss, NID_subject_key_identifier, "hash");
  if (issuer) add_ext(c.get(), iss, NID_authority_key_identifier, "keyid:always");
  if (X509_sign(c.get(), issuer_key ? issuer_key : key, EVP_sha256()) == 0)
    throw std::runtime_error("cannot sign the certificate of " + cn + ": " + ssl_error());
  return c;
}

// S/MIME, clear-signed with a detached signature over the text (what
// `openssl smime -sign -text -signer CA -inkey KEY` writes and Fast DDS verifies with
// PKCS7_verify(..., PKCS7_TEXT)).
std::string smime_sign(const std::string& text, X509* signer, EVP_PKEY* key) {
  const int flags = PKCS7_DETACHED | PKCS7_STREAM | PKCS7_TEXT;
  Bio in = mem_bio(text);
  std::unique_ptr<PKCS7, P7Free> p7(PKCS7_sign(signer, key, nullptr, in.get(), flags));
  if (!p7) throw std::runtime_error("cannot S/MIME-sign: " + ssl_error());
  Bio out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1)
    throw std::runtime_error("cannot write S/MIME: " + ssl_error());
  return bio_text(out.get());
}

// Verifies an S/MIME file against `ca` as Fast DDS does; returns the signed text.
std::string smime_verify(const std::string& file, X509* ca, const std::string& ca_file) {
  const std::string text = read_text(file);
  Bio in = mem_bio(text);
  BIO* indata = nullptr;
  std::unique_ptr<PKCS7, P7Free> p7(SMIME_read_PKCS7(in.get(), &indata));
  Bio indata_owner(indata);
  if (!p7) fail(file, "not an S/MIME signed document (" + ssl_error() + ")");
  Store st = store_of(ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, st.get(), indata, out.get(), PKCS7_TEXT) != 1)
    fail(file, "signature does not verify against the permissions CA " + ca_file +
                   " (changed after signing, or signed by another CA: " + ssl_error() + ")");
  return bio_text(out.get());
}

// Local time "YYYY-MM-DDTHH:MM:SS": Fast DDS reads the validity of a grant with mktime().
std::string local_time_text(std::time_t t) {
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::time_t parse_local_time(const std::string& s, bool& ok) {
  std::tm tm{};
  std::istringstream is(s);
  is >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  ok = !is.fail();
  tm.tm_isdst = -1;
  return ok ? std::mktime(&tm) : 0;
}

std::string between(const std::string& text, const std::string& open, const std::string& close) {
  const auto a = text.find(open);
  if (a == std::string::npos) return "";
  const auto b = text.find(close, a + open.size());
  if (b == std::string::npos) return "";
  std::string v = text.substr(a + open.size(), b - a - open.size());
  const auto f = v.find_first_not_of(" \t\r\n");
  const auto l = v.find_last_not_of(" \t\r\n");
  return f == std::string::npos ? "" : v.substr(f, l - f + 1);
}

constexpr const char* kDomains =
    "<domains><id_range><min>0</min><max>232</max></id_range></domains>";

// Governance (DDS-Security 1.1 §9.4.1.2): one rule for every domain; an unauthenticated
// participant is never admitted, joining is access-controlled, discovery, liveliness and whole
// RTPS messages are encrypted, and every fjr topic is read- and write-access-controlled with
// its data and submessages encrypted.
std::string governance_xml() {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_domain_governance.xsd\">\n"
       "  <domain_access_rules>\n"
       "    <domain_rule>\n"
       "      "
    << kDomains
    << "\n"
       "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
       "      <topic_access_rules>\n"
       "        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
       "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n"
       "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return x.str();
}

// The partitions a grant allows (fnmatch patterns, as Fast DDS matches them): every lane's
// scoped partitions and the status partitions, or those of lanes 0..lanes-1 only.
std::vector<std::string> partitions_for(int lanes) {
  if (lanes <= 0) return {"fjr.*"};
  std::vector<std::string> p = {"fjr.status", "fjr.status.*"};
  for (int l = 0; l < lanes; ++l) {
    p.push_back(lane_partition(static_cast<std::uint32_t>(l)));
    p.push_back(lane_partition(static_cast<std::uint32_t>(l)) + ".*");
  }
  return p;
}

std::string permissions_xml(const std::string& role, const std::string& subject,
                            std::time_t not_before, std::time_t not_after, int lanes) {
  const RoleGrant g = role_grant(role);
  std::ostringstream parts;
  parts << "<partitions>";
  for (const auto& p : partitions_for(lanes)) parts << "<partition>" << p << "</partition>";
  parts << "</partitions>";
  auto block = [&](const char* tag, const std::vector<std::string>& topics) {
    std::ostringstream b;
    if (topics.empty()) return std::string();
    b << "        <" << tag << "><topics>";
    for (const auto& t : topics) b << "<topic>" << t << "</topic>";
    b << "</topics>" << parts.str() << "</" << tag << ">\n";
    return b.str();
  };
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-Security/20170801/"
       "omg_shared_ca_permissions.xsd\">\n"
       "  <permissions>\n"
       "    <grant name=\"fjr_"
    << role << "\">\n      <subject_name>" << xml_escape(subject)
    << "</subject_name>\n      <validity><not_before>" << local_time_text(not_before)
    << "</not_before><not_after>" << local_time_text(not_after)
    << "</not_after></validity>\n      <allow_rule>\n        " << kDomains << "\n"
    << block("publish", g.publish) << block("subscribe", g.subscribe)
    << "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n"
       "</dds>\n";
  return x.str();
}

bool exists(const std::string& f) {
  std::error_code ec;
  return fs::exists(f, ec);
}

void make_dir(const std::string& d, fs::perms perms) {
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec) fail(d, "cannot create the directory (" + ec.message() + ")");
  fs::permissions(d, perms, ec);
}

// A CA key and its self-signed certificate: created, or kept when both exist (without force).
std::pair<Cert, Key> ensure_ca(const std::string& cert_file, const std::string& key_file,
                               const std::string& cn, const SecurityInitOptions& o,
                               std::ostream& log, bool& renewed) {
  if (!o.force && exists(key_file)) {
    Key k = load_key(key_file);
    if (exists(cert_file)) {
      Cert c = load_cert(cert_file);
      if (X509_check_private_key(c.get(), k.get()) != 1)
        fail(cert_file, "does not belong to the key " + key_file + " (use --force to start over)");
      log << "kept    " << cert_file << " and " << key_file << "\n";
      renewed = false;
      return {std::move(c), std::move(k)};
    }
    Cert c =
        make_cert(cn, k.get(), nullptr, nullptr, true, o.not_before_offset_s, 86400LL * o.days);
    write_file(cert_file, pem_of(c.get()), 0644);
    log << "created " << cert_file << " (key " << key_file << " kept)\n";
    renewed = true;
    return {std::move(c), std::move(k)};
  }
  Key k = new_key(key_file);
  write_file(key_file, pem_of(k.get()), 0600);
  Cert c = make_cert(cn, k.get(), nullptr, nullptr, true, o.not_before_offset_s, 86400LL * o.days);
  write_file(cert_file, pem_of(c.get()), 0644);
  log << "created " << cert_file << " and " << key_file << " (0600)\n";
  renewed = true;
  return {std::move(c), std::move(k)};
}

}  // namespace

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

// ------------------------------------------------------------------ init

void security_init(const SecurityInitOptions& o, std::ostream& log) {
  if (o.dir.empty()) throw InputError("command line", "DIR", "a directory", "\"\"");
  if (o.days < 1 || o.days > 36500)
    throw InputError("command line", "--days", "an integer from 1 to 36500",
                     std::to_string(o.days));
  if (o.lanes < 0 || o.lanes > 64)
    throw InputError("command line", "--lanes", "an integer from 1 to 64 (0: any lane)",
                     std::to_string(o.lanes));
  if (o.roles.empty()) throw InputError("command line", "--roles", "at least one role", "none");
  for (const auto& r : o.roles) {
    const auto& all = security_roles();
    if (std::find(all.begin(), all.end(), r) == all.end())
      throw InputError("command line", "--roles",
                       "roles from plant, reference, controller, optimizer, launcher", r);
  }
  const SecurityFiles shared = security_files(o.dir, "");
  make_dir(o.dir, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                      fs::perms::others_read | fs::perms::others_exec);
  make_dir((fs::path(o.dir) / "private").string(), fs::perms::owner_all);

  bool id_new = false, perm_new = false;
  auto [id_ca, id_key] =
      ensure_ca(shared.identity_ca, shared.identity_ca_key, "fjr identity CA", o, log, id_new);
  auto [perm_ca, perm_key] = ensure_ca(shared.permissions_ca, shared.permissions_ca_key,
                                       "fjr permissions CA", o, log, perm_new);

  const std::time_t now = std::time(nullptr);
  const std::time_t not_before = now + static_cast<std::time_t>(o.not_before_offset_s);
  const std::time_t not_after = now + static_cast<std::time_t>(86400LL * o.days);

  const std::string gov = governance_xml();
  write_file(shared.governance_xml, gov, 0644);
  write_file(shared.governance, smime_sign(gov, perm_ca.get(), perm_key.get()), 0644);
  log << "signed  " << shared.governance << "\n";

  for (const auto& role : o.roles) {
    const SecurityFiles f = security_files(o.dir, role);
    make_dir((fs::path(o.dir) / role).string(), fs::perms::owner_all);
    Key k;
    Cert c;
    const bool keep_key = !o.force && exists(f.private_key);
    if (keep_key) {
      k = load_key(f.private_key);
      if (!id_new && exists(f.certificate)) {
        c = load_cert(f.certificate);
        if (X509_check_private_key(c.get(), k.get()) != 1) c.reset();
      }
    } else {
      k = new_key(f.private_key);
      write_file(f.private_key, pem_of(k.get()), 0600);
    }
    if (!c) {
      c = make_cert("fjr " + role, k.get(), id_ca.get(), id_key.get(), false, o.not_before_offset_s,
                    86400LL * o.days);
      write_file(f.certificate, pem_of(c.get()), 0644);
      log << "created " << f.certificate << (keep_key ? " (key kept)" : "") << "\n";
    } else {
      log << "kept    " << f.certificate << " and " << f.private_key << "\n";
    }
    if (!keep_key) log << "created " << f.private_key << " (0600)\n";
    const std::string subject = name_rfc2253(X509_get_subject_name(c.get()));
    const std::string xml = permissions_xml(role, subject, not_before, not_after, o.lanes);
    write_file(f.permissions_xml, xml, 0644);
    write_file(f.permissions, smime_sign(xml, perm_ca.get(), perm_key.get()), 0644);
    log << "signed  " << f.permissions << " (" << subject << ")\n";
  }
}

void issue_certificate(const std::string& ca_cert, const std::string& ca_key, const std::string& cn,
                       const std::string& cert_out, const std::string& key_out,
                       long long not_before_s, long long not_after_s) {
  Cert ca = load_cert(ca_cert);
  Key cak = load_key(ca_key);
  Key k = new_key(key_out);
  Cert c = make_cert(cn, k.get(), ca.get(), cak.get(), false, not_before_s, not_after_s);
  write_file(key_out, pem_of(k.get()), 0600);
  write_file(cert_out, pem_of(c.get()), 0644);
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
