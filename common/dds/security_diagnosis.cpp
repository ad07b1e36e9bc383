#include "common/dds/security_diagnosis.hpp"

#include <cstdio>
#include <memory>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

namespace flotilla::dds {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File open_file(const std::string& path) { return File(std::fopen(path.c_str(), "r")); }

}  // namespace

std::string diagnose_identity(const std::string& dir, const std::string& identity) {
  const std::string cert_path = dir + "/" + identity + "/cert.pem";
  File cert_file = open_file(cert_path);
  File ca_file = open_file(dir + "/identity_ca.pem");
  if (!cert_file || !ca_file) return "cannot read " + cert_path + " or the fleet's identity_ca.pem";
  std::unique_ptr<X509, decltype(&X509_free)> cert(PEM_read_X509(cert_file.get(), nullptr, nullptr, nullptr), X509_free);
  std::unique_ptr<X509, decltype(&X509_free)> ca(PEM_read_X509(ca_file.get(), nullptr, nullptr, nullptr), X509_free);
  if (!cert || !ca) return cert_path + " or identity_ca.pem is not a PEM certificate";
  std::unique_ptr<X509_STORE, decltype(&X509_STORE_free)> store(X509_STORE_new(), X509_STORE_free);
  X509_STORE_add_cert(store.get(), ca.get());
  unsigned long flags = 0;
  if (File crl_file = open_file(dir + "/identity_crl.pem")) {
    if (X509_CRL* crl = PEM_read_X509_CRL(crl_file.get(), nullptr, nullptr, nullptr)) {
      X509_STORE_add_crl(store.get(), crl);
      X509_CRL_free(crl);
      flags = X509_V_FLAG_CRL_CHECK;
    }
  }
  std::unique_ptr<X509_STORE_CTX, decltype(&X509_STORE_CTX_free)> ctx(X509_STORE_CTX_new(), X509_STORE_CTX_free);
  if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1) return "cannot verify " + cert_path;
  X509_STORE_CTX_set_flags(ctx.get(), flags);
  if (X509_verify_cert(ctx.get()) == 1) return "";
  const int code = X509_STORE_CTX_get_error(ctx.get());
  std::string reason = X509_verify_cert_error_string(code);
  if (code == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY || code == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT ||
      code == X509_V_ERR_CERT_SIGNATURE_FAILURE) {
    reason += " (not signed by the fleet's identity CA)";
  }
  return "certificate " + cert_path + ": " + reason;
}

}  // namespace flotilla::dds
