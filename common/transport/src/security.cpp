// Checks of a participant's DDS Security files with OpenSSL, the library both vendors' plugins
// use, so that a bad keystore is one line naming the file (exit 2) instead of a vendor's log.
#include "amsys/transport/security.hpp"

#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <vector>

#include "amsys/transport/openssl.hpp"
#include "amsys/util/errors.hpp"

namespace amsys::transport {
namespace {

using openssl::Bio;
using openssl::Cert;
using openssl::Key;
using openssl::Pkcs7;
using openssl::Store;

[[noreturn]] void fail(const std::string& file, const std::string& reason) {
  throw UsageError(file + ": " + reason);
}

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

void check_readable(const std::string& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) fail(file, "missing");
  if (!S_ISREG(st.st_mode)) fail(file, "not a regular file");
  if (::access(file.c_str(), R_OK) != 0) fail(file, "not readable by this user");
}

Bio open_file(const std::string& file) {
  check_readable(file);
  Bio bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) fail(file, "cannot open");
  return bio;
}

Cert read_cert(const std::string& file) {
  Bio bio = open_file(file);
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) fail(file, "not a PEM certificate (" + openssl_error() + ")");
  return cert;
}

std::string time_text(const ASN1_TIME* t) {
  std::tm tm{};
  if (ASN1_TIME_to_tm(t, &tm) != 1) return "?";
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

void check_valid_now(const std::string& file, const X509* cert) {
  if (X509_cmp_current_time(X509_get0_notBefore(cert)) > 0) {
    fail(file, "certificate not valid before " + time_text(X509_get0_notBefore(cert)));
  }
  if (X509_cmp_current_time(X509_get0_notAfter(cert)) < 0) {
    fail(file, "certificate expired on " + time_text(X509_get0_notAfter(cert)));
  }
}

// The signed content of an S/MIME file (governance or permissions), verified against the CA.
std::string read_signed(const std::string& file, X509* ca, const std::string& ca_file) {
  Bio bio = open_file(file);
  BIO* content_raw = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(bio.get(), &content_raw));
  Bio content(content_raw);
  if (!p7) fail(file, "not an S/MIME signed document (" + openssl_error() + ")");
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    fail(file, "signature does not verify against " + ca_file + " (" + openssl_error() + ")");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(std::max(n, 0L)));
}

// Every text between <tag ...> and </tag> in `xml`, in order (attributes of the tag skipped).
std::vector<std::string> elements(const std::string& xml, const std::string& tag) {
  std::vector<std::string> out;
  const std::string open = "<" + tag, close = "</" + tag + ">";
  for (std::size_t at = xml.find(open); at != std::string::npos; at = xml.find(open, at + 1)) {
    const std::size_t after = at + open.size();
    if (after >= xml.size() || (xml[after] != '>' && xml[after] != ' ')) continue;
    const std::size_t begin = xml.find('>', after);
    if (begin == std::string::npos) break;
    const std::size_t end = xml.find(close, begin);
    if (end == std::string::npos) break;
    out.push_back(xml.substr(begin + 1, end - begin - 1));
    at = end;
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// Whether the <domains> of a governance rule or a grant include `domain`; "" if so, else the
// domains it lists.
std::string domains_exclude(const std::string& xml, int domain) {
  std::string listed;
  for (const std::string& domains : elements(xml, "domains")) {
    for (const std::string& id : elements(domains, "id")) {
      if (std::atoi(trim(id).c_str()) == domain) return "";
      listed += (listed.empty() ? "" : ", ") + trim(id);
    }
    for (const std::string& range : elements(domains, "id_range")) {
      const auto lo = elements(range, "min"), hi = elements(range, "max");
      const int min = lo.empty() ? 0 : std::atoi(trim(lo[0]).c_str());
      const int max = hi.empty() ? kMaxDomainId : std::atoi(trim(hi[0]).c_str());
      if (domain >= min && domain <= max) return "";
      listed += (listed.empty() ? "" : ", ") + std::to_string(min) + "-" + std::to_string(max);
    }
  }
  return listed.empty() ? "none" : listed;
}

// A distinguished name as its sorted "TYPE=value" attributes (both vendors compare names so).
std::vector<std::string> name_attributes(const std::string& name) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t comma = std::min(name.find(',', start), name.size());
    std::string part = trim(name.substr(start, comma - start));
    const auto eq = part.find('=');
    if (eq != std::string::npos) part = trim(part.substr(0, eq)) + "=" + trim(part.substr(eq + 1));
    if (!part.empty()) out.push_back(part);
    start = comma + 1;
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string subject_text(const X509* cert) {
  Bio bio(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<std::size_t>(std::max(n, 0L)));
}

// "YYYY-MM-DDTHH:MM:SS" (the permissions' validity, UTC) as seconds since the epoch; -1 if not.
long long iso_seconds(const std::string& text) {
  std::tm tm{};
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &tm.tm_sec) != 6) {
    return -1;
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<long long>(timegm(&tm));
}

}  // namespace

std::string identity_folder(const std::string& keystore, const std::string& identity,
                            Vendor vendor) {
  return keystore + "/identities/" + identity + "." + std::string(vendor_name(vendor));
}

SecurityFiles keystore_files(const std::string& keystore, const std::string& identity,
                             Vendor vendor) {
  // The vendors resolve relative paths against their own working directory: give them absolute.
  std::error_code ec;
  std::string root = std::filesystem::absolute(keystore, ec).lexically_normal().string();
  if (ec) root = keystore;
  while (root.size() > 1 && root.back() == '/') root.pop_back();
  const std::string id = identity_folder(root, identity, vendor);
  return SecurityFiles{.identity_ca = root + "/identity_ca.pem",
                       .identity_certificate = id + "/cert.pem",
                       .private_key = id + "/key.pem",
                       .permissions_ca = root + "/permissions_ca.pem",
                       .governance = root + "/governance.p7s",
                       .permissions = id + "/permissions.p7s"};
}

SecurityFiles check_keystore(const SecurityConfig& security, Vendor vendor, int domain) {
  if (security.identity.empty()) throw UsageError("--security: no identity given");
  struct stat st {};
  if (::stat(security.keystore.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    fail(security.keystore, "no such keystore folder (make one with amsys-security)");
  }
  const SecurityFiles f = keystore_files(security.keystore, security.identity, vendor);
  const std::string folder = identity_folder(security.keystore, security.identity, vendor);
  if (::stat(folder.c_str(), &st) != 0) {
    fail(folder, "missing: the keystore has no identity '" + security.identity + "' for " +
                     std::string(vendor_name(vendor)));
  }

  const Cert identity_ca = read_cert(f.identity_ca);
  check_valid_now(f.identity_ca, identity_ca.get());
  const Cert cert = read_cert(f.identity_certificate);
  check_valid_now(f.identity_certificate, cert.get());
  if (X509_verify(cert.get(), X509_get0_pubkey(identity_ca.get())) != 1) {
    ERR_clear_error();
    fail(f.identity_certificate, "not issued by " + f.identity_ca);
  }

  check_readable(f.private_key);
  if (::stat(f.private_key.c_str(), &st) == 0 && (st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    fail(f.private_key,
         std::string("private key readable by others (mode ") + mode + "; chmod 600 it)");
  }
  {
    Bio bio = open_file(f.private_key);
    const Key key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!key) fail(f.private_key, "not a PEM private key (" + openssl_error() + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      fail(f.private_key, "does not belong to " + f.identity_certificate);
    }
  }

  const Cert permissions_ca = read_cert(f.permissions_ca);
  check_valid_now(f.permissions_ca, permissions_ca.get());
  const std::string governance = read_signed(f.governance, permissions_ca.get(), f.permissions_ca);
  if (const std::string d = domains_exclude(governance, domain); !d.empty()) {
    fail(f.governance, "governs domains " + d + ", not domain " + std::to_string(domain));
  }
  const std::string permissions =
      read_signed(f.permissions, permissions_ca.get(), f.permissions_ca);
  const std::string subject = subject_text(cert.get());
  bool granted = false;
  for (const std::string& grant : elements(permissions, "grant")) {
    const auto names = elements(grant, "subject_name");
    if (names.empty() || name_attributes(names[0]) != name_attributes(subject)) continue;
    granted = true;
    if (const std::string d = domains_exclude(grant, domain); !d.empty()) {
      fail(f.permissions, "grants domains " + d + ", not domain " + std::to_string(domain));
    }
    const long long now = static_cast<long long>(std::time(nullptr));
    const auto before = elements(grant, "not_before"), after = elements(grant, "not_after");
    if (!before.empty() && iso_seconds(trim(before[0])) > now) {
      fail(f.permissions, "grant not valid before " + trim(before[0]) + " UTC");
    }
    if (!after.empty() && iso_seconds(trim(after[0])) >= 0 && iso_seconds(trim(after[0])) < now) {
      fail(f.permissions, "grant expired on " + trim(after[0]) + " UTC");
    }
  }
  if (!granted) fail(f.permissions, "grants nothing to " + subject);
  return f;
}

std::optional<SecurityFiles> participant_security(const ParticipantConfig& config) {
  if (config.security.keystore.empty()) return std::nullopt;
  return check_keystore(config.security, config.vendor, config.domain);
}

std::string security_guid_prefix(const std::string& certificate_file) {
  const Cert cert = read_cert(certificate_file);
  unsigned char* der = nullptr;
  const int size = i2d_X509_NAME(X509_get_subject_name(cert.get()), &der);
  if (size <= 0) fail(certificate_file, "cannot encode the subject name");
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int md_size = 0;
  const bool ok =
      EVP_Digest(der, static_cast<std::size_t>(size), md, &md_size, EVP_sha256(), nullptr) == 1;
  OPENSSL_free(der);
  if (!ok) fail(certificate_file, "cannot hash the subject name");
  std::string hex;
  unsigned char high_bit = 0x80;
  for (int i = 0; i < 6; ++i) {
    const unsigned char byte = static_cast<unsigned char>(high_bit | (md[i] >> 1));
    high_bit = static_cast<unsigned char>(md[i] << 7);
    char two[3];
    std::snprintf(two, sizeof two, "%02x", byte);
    hex += two;
  }
  return hex;
}

}  // namespace amsys::transport
