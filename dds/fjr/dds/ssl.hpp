#pragma once
// The OpenSSL pieces both halves of DDS-Security use: owning pointers, reading certificates,
// keys and S/MIME documents, the validity checks and the local-time text of grants. The checks
// a participant runs (security.cpp) and `fjr security init` (apps/security_init.cpp) share them.
#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>

#include <ctime>
#include <memory>
#include <string>

namespace fjr::ssl {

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
std::string ssl_error();
// Throws SecurityError(file, what) (the OpenSSL error queue cleared).
[[noreturn]] void fail(const std::string& file, const std::string& what);
// The whole file, or SecurityError: missing, not a regular file, unreadable.
std::string read_text(const std::string& file);
Bio mem_bio(const std::string& text);
std::string bio_text(BIO* b);
Cert load_cert(const std::string& file);  // PEM
Key load_key(const std::string& file);    // PEM, no passphrase
std::string asn1_time_text(const ASN1_TIME* t);
std::string name_rfc2253(const X509_NAME* n);
// A certificate within its validity, else SecurityError naming `file`.
void check_validity(const std::string& file, X509* c);
Store store_of(X509* ca);
// Verifies an S/MIME file against `ca` as Fast DDS does; returns the signed text.
std::string smime_verify(const std::string& file, X509* ca, const std::string& ca_file);
// Local time "YYYY-MM-DDTHH:MM:SS": Fast DDS reads the validity of a grant with mktime().
std::string local_time_text(std::time_t t);
std::time_t parse_local_time(const std::string& s, bool& ok);
// The trimmed text between the first `open` and the next `close`; "" if absent.
std::string between(const std::string& text, const std::string& open, const std::string& close);

}  // namespace fjr::ssl
