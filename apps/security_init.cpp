// `fjr security init` (docs/security.md): the two CAs, every role's key, certificate and signed
// permissions, and the signed governance, written with OpenSSL's C API (no child process).
#include "fjr/apps/security_init.hpp"

#include <fcntl.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/rand.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "fjr/core/names.hpp"
#include "fjr/core/text.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/dds/security.hpp"
#include "fjr/dds/ssl.hpp"

namespace fjr {

namespace fs = std::filesystem;
using namespace ssl;

namespace {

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

}  // namespace fjr
