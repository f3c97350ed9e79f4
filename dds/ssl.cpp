#include "fjr/dds/ssl.hpp"

#include <openssl/err.h>
#include <openssl/pem.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "fjr/dds/security.hpp"

namespace fjr::ssl {

namespace fs = std::filesystem;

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

std::string bio_text(BIO* b) {
  char* p = nullptr;
  const long n = BIO_get_mem_data(b, &p);
  return std::string(p, static_cast<std::size_t>(n));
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

}  // namespace fjr::ssl
