// amsys-security: makes a DDS Security keystore from deploy/security/policy.yaml
// (docs/security.md). Two CAs (identity, permissions), one certificate and key per identity and
// vendor, signed permissions per identity and vendor, the domain's signed governance. The
// certificate subjects are chosen so that every Cyclone DDS participant's GUID prefix is below
// every Fast DDS participant's: across vendors the Cyclone side then starts each handshake, the
// one direction both vendors complete (docs/security.md, "Who starts the handshake").
#include <fcntl.h>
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
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "amsys/transport/openssl.hpp"
#include "amsys/transport/security.hpp"
#include "amsys/transport/topics.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/config.hpp"
#include "amsys/util/errors.hpp"

namespace {

using namespace amsys;
using amsys::transport::Vendor;
namespace fs = std::filesystem;

using transport::openssl::Bio;
using transport::openssl::Cert;
using transport::openssl::Key;
using transport::openssl::Name;
using transport::openssl::Pkcs7;

constexpr Vendor kVendors[] = {Vendor::cyclonedds, Vendor::fastdds};
constexpr long kCaDays = 3650;
// Cyclone DDS 0.10 refuses governance and permissions naming a domain id above 230 (the project
// allows 232, transport::kMaxDomainId).
constexpr int kMaxSecureDomainId = 230;

[[noreturn]] void openssl_fail(const std::string& what) {
  const unsigned long e = ERR_get_error();
  char buf[256] = "unknown OpenSSL error";
  if (e != 0) ERR_error_string_n(e, buf, sizeof buf);
  throw std::runtime_error(what + " failed: " + buf);
}

// ---- policy -----------------------------------------------------------------------------------

struct Identity {
  std::string name;
  std::string used_by;
  std::vector<std::string> publish, subscribe;  // DDS topic names
};

struct Policy {
  int domain_min = 0, domain_max = kMaxSecureDomainId;
  std::set<std::string> encrypted;  // DDS topic names
  std::vector<Identity> identities;
};

std::vector<std::string> topic_list(const util::ConfigNode& node, const std::string& key) {
  std::vector<std::string> out;
  if (!node.has(key)) return out;
  const YAML::Node list = node.raw()[key];
  if (!list.IsSequence()) node.fail(key, "expected a list of topic names");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string name = list[i].as<std::string>();
    if (name == "*") {
      for (const auto& t : transport::all_topics()) out.emplace_back(t.name);
      continue;
    }
    const auto id = transport::find_topic(name);
    if (!id) node.fail(key, "unknown topic '" + name + "' (see amsys-topic list)");
    out.emplace_back(transport::topic_spec(*id).name);
  }
  return out;
}

Policy load_policy(const std::string& file) {
  const util::ConfigNode root = util::ConfigNode::load_file(file);
  root.only_keys({"domains", "encrypted_topics", "identities"});
  Policy p;
  if (root.has("domains")) {
    const util::ConfigNode d = root.child("domains");
    d.only_keys({"min", "max"});
    p.domain_min = static_cast<int>(d.number_in("min", 0, kMaxSecureDomainId));
    p.domain_max = static_cast<int>(d.number_in("max", p.domain_min, kMaxSecureDomainId));
  }
  for (const std::string& t : topic_list(root, "encrypted_topics")) p.encrypted.insert(t);
  const util::ConfigNode ids = root.child("identities");
  for (const std::string& name : ids.keys()) {
    const util::ConfigNode n = ids.child(name);
    n.only_keys({"used_by", "publish", "subscribe"});
    if (name.empty() ||
        name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-") != std::string::npos) {
      ids.fail(name, "an identity name is lower-case letters, digits and '-'");
    }
    p.identities.push_back(
        {name, n.text_or("used_by", ""), topic_list(n, "publish"), topic_list(n, "subscribe")});
  }
  if (p.identities.empty()) root.fail("identities", "no identity");
  return p;
}

// ---- files ------------------------------------------------------------------------------------

bool exists(const std::string& path) {
  return fs::exists(path);
}

void make_dir(const std::string& dir) {
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace);
}

// Writes via a temporary file and a rename, so that a reader never sees half a file; `mode` is
// set before any byte is written (0600 for private keys).
void write_file(const std::string& path, const std::string& data, mode_t mode) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, mode);
  if (fd < 0) throw std::runtime_error("cannot write " + tmp);
  ::fchmod(fd, mode);
  const bool ok = ::write(fd, data.data(), data.size()) == static_cast<ssize_t>(data.size());
  ::close(fd);
  if (!ok) throw std::runtime_error("cannot write " + tmp);
  fs::rename(tmp, path);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string bio_text(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return std::string(data, static_cast<std::size_t>(n > 0 ? n : 0));
}

// ---- keys and certificates --------------------------------------------------------------------

Key new_key() {
  Key key(EVP_EC_gen("P-256"));
  if (!key) openssl_fail("EVP_EC_gen(P-256)");
  return key;
}

std::string key_pem(EVP_PKEY* key) {
  Bio bio(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_PrivateKey(bio.get(), key, nullptr, nullptr, 0, nullptr, nullptr) != 1) {
    openssl_fail("PEM_write_bio_PrivateKey");
  }
  return bio_text(bio.get());
}

std::string cert_pem(X509* cert) {
  Bio bio(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_X509(bio.get(), cert) != 1) openssl_fail("PEM_write_bio_X509");
  return bio_text(bio.get());
}

Key read_key(const std::string& file) {
  Bio bio(BIO_new_file(file.c_str(), "r"));
  Key key(bio ? PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr) : nullptr);
  if (!key) throw ConfigError(file + ": not a readable PEM private key");
  return key;
}

Cert read_cert(const std::string& file) {
  Bio bio(BIO_new_file(file.c_str(), "r"));
  Cert cert(bio ? PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr) : nullptr);
  if (!cert) throw ConfigError(file + ": not a readable PEM certificate");
  return cert;
}

// "CN=...,OU=...,O=amsys" as an X509_NAME (UTF8String values, in this order).
Name make_name(const std::vector<std::pair<std::string, std::string>>& attributes) {
  Name name(X509_NAME_new());
  for (const auto& [type, value] : attributes) {
    if (X509_NAME_add_entry_by_txt(name.get(), type.c_str(), MBSTRING_UTF8,
                                   reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1,
                                   0) != 1) {
      openssl_fail("X509_NAME_add_entry_by_txt(" + type + ")");
    }
  }
  return name;
}

std::string rfc2253(const X509_NAME* name) {
  Bio bio(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(bio.get(), name, 0, XN_FLAG_RFC2253);
  return bio_text(bio.get());
}

// The top bit of SHA-256 over the DER of `name`: the second bit of the GUID prefix both vendors
// derive from it (its first bit is always set), so 0 puts a participant in the lower half.
bool upper_half(const X509_NAME* name) {
  unsigned char* der = nullptr;
  const int size = i2d_X509_NAME(name, &der);
  if (size <= 0) openssl_fail("i2d_X509_NAME");
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int md_size = 0;
  const int ok =
      EVP_Digest(der, static_cast<std::size_t>(size), md, &md_size, EVP_sha256(), nullptr);
  OPENSSL_free(der);
  if (ok != 1) openssl_fail("EVP_Digest");
  return (md[0] & 0x80) != 0;
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) openssl_fail(std::string("extension ") + value);
  X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
}

struct Validity {
  std::time_t from = 0;
  long days = 365;
};

// A certificate for `key` named `subject`, signed by `issuer_key` (self-signed when `issuer` is
// null). CAs: keyCertSign and digitalSignature (the vendors check the S/MIME signer's
// digitalSignature); identities: digitalSignature (the handshake's ECDSA signatures).
Cert make_cert(EVP_PKEY* key, const X509_NAME* subject, X509* issuer, EVP_PKEY* issuer_key, bool ca,
               std::time_t from, long days) {
  Cert cert(X509_new());
  X509_set_version(cert.get(), 2);
  unsigned char serial[16];
  if (RAND_bytes(serial, sizeof serial) != 1) openssl_fail("RAND_bytes");
  serial[0] &= 0x7f;  // a positive serial number
  BIGNUM* bn = BN_bin2bn(serial, sizeof serial, nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(cert.get()));
  BN_free(bn);
  ASN1_TIME_set(X509_getm_notBefore(cert.get()), from);
  ASN1_TIME_set(X509_getm_notAfter(cert.get()), from + days * 86400L);
  X509_set_subject_name(cert.get(), subject);
  X509_set_issuer_name(cert.get(), issuer ? X509_get_subject_name(issuer) : subject);
  X509_set_pubkey(cert.get(), key);
  X509* issuer_cert = issuer ? issuer : cert.get();
  if (ca) {
    add_extension(cert.get(), issuer_cert, NID_basic_constraints, "critical,CA:TRUE");
    add_extension(cert.get(), issuer_cert, NID_key_usage,
                  "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_extension(cert.get(), issuer_cert, NID_basic_constraints, "critical,CA:FALSE");
    add_extension(cert.get(), issuer_cert, NID_key_usage, "critical,digitalSignature");
  }
  add_extension(cert.get(), issuer_cert, NID_subject_key_identifier, "hash");
  if (X509_sign(cert.get(), issuer_key ? issuer_key : key, EVP_sha256()) <= 0) {
    openssl_fail("X509_sign");
  }
  return cert;
}

// S/MIME, detached, text: the form both vendors verify governance and permissions in.
std::string smime_sign(const std::string& text, X509* ca, EVP_PKEY* ca_key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Pkcs7 p7(PKCS7_sign(ca, ca_key, nullptr, in.get(), flags));
  if (!p7) openssl_fail("PKCS7_sign");
  Bio out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1) {
    openssl_fail("SMIME_write_PKCS7");
  }
  return bio_text(out.get());
}

std::string iso_time(std::time_t t) {
  char buf[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::time_t cert_time(const ASN1_TIME* t) {
  std::tm tm{};
  ASN1_TIME_to_tm(t, &tm);
  return timegm(&tm);
}

// ---- governance and permissions -----------------------------------------------------------------

std::string domains_xml(const Policy& p, const std::string& indent) {
  return indent + "<domains><id_range><min>" + std::to_string(p.domain_min) + "</min><max>" +
         std::to_string(p.domain_max) + "</max></id_range></domains>\n";
}

std::string topic_rule(const std::string& expression, bool encrypted) {
  return "        <topic_rule>\n"
         "          <topic_expression>" +
         expression +
         "</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>" +
         (encrypted ? "ENCRYPT" : "NONE") +
         "</metadata_protection_kind>\n"
         "          <data_protection_kind>NONE</data_protection_kind>\n"
         "        </topic_rule>\n";
}

// No unauthenticated participant; joining, reading and writing every topic under access control;
// discovery and liveliness encrypted; the policy's topics encrypted.
//
// An encrypted topic is protected per submessage (metadata_protection_kind ENCRYPT: the whole DATA
// submessage, payload included, and the heartbeats and acknowledgments), not per payload
// (data_protection_kind): with payload protection only, a Cyclone DDS 0.10 reader has no key
// material of its own and sends its writers no crypto tokens, and a Fast DDS 2.9 writer waits for
// those tokens before it pairs with the reader, forever (docs/security.md, "Across vendors").
std::string governance_xml(const Policy& p) {
  std::string x =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- Made by amsys-security from deploy/security/policy.yaml (docs/security.md). -->\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation="
      "\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
      "  <domain_access_rules>\n"
      "    <domain_rule>\n" +
      domains_xml(p, "      ") +
      "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
      "      <enable_join_access_control>true</enable_join_access_control>\n"
      "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
      "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
      "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
      "      <topic_access_rules>\n";
  for (const auto& t : transport::all_topics()) {
    x += topic_rule(std::string(t.name), p.encrypted.count(std::string(t.name)) > 0);
  }
  x += "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return x;
}

std::string topics_xml(const std::string& what, const std::vector<std::string>& topics) {
  if (topics.empty()) return "";
  std::string x = "        <" + what + ">\n          <topics>\n";
  for (const std::string& t : topics) x += "            <topic>" + t + "</topic>\n";
  return x + "          </topics>\n        </" + what + ">\n";
}

std::string permissions_xml(const Policy& p, const Identity& id, Vendor vendor,
                            const std::string& subject, std::time_t from, std::time_t until) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!-- Made by amsys-security from deploy/security/policy.yaml (docs/security.md). -->\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation="
         "\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n"
         "    <grant name=\"" +
         id.name + "." + std::string(transport::vendor_name(vendor)) +
         "\">\n"
         "      <subject_name>" +
         subject +
         "</subject_name>\n"
         "      <validity>\n"
         "        <not_before>" +
         iso_time(from) +
         "</not_before>\n"
         "        <not_after>" +
         iso_time(until) +
         "</not_after>\n"
         "      </validity>\n"
         "      <allow_rule>\n" +
         domains_xml(p, "        ") + topics_xml("publish", id.publish) +
         topics_xml("subscribe", id.subscribe) +
         "      </allow_rule>\n"
         "      <default>DENY</default>\n"
         "    </grant>\n"
         "  </permissions>\n"
         "</dds>\n";
}

// ---- the keystore -----------------------------------------------------------------------------

struct Options {
  std::string policy;
  std::string keystore;
  bool force = false;
  std::vector<std::string> rotate;
  long days = 365;
  std::string valid_from;  // YYYY-MM-DD; empty: now
  std::string domains;     // MIN-MAX or ID; empty: the policy's
};

struct Ca {
  Cert cert;
  Key key;
};

// The CA of `kind` ("identity" or "permissions"): kept if both files are there, made if neither
// is; half a CA is refused (its other half would be overwritten).
Ca ca(const std::string& keystore, const std::string& kind, const Validity& v, bool& made) {
  const std::string cert_file = keystore + "/" + kind + "_ca.pem";
  const std::string key_file = keystore + "/private/" + kind + "_ca.key";
  if (exists(cert_file) && exists(key_file)) return Ca{read_cert(cert_file), read_key(key_file)};
  if (exists(cert_file) || exists(key_file)) {
    throw ConfigError((exists(cert_file) ? key_file : cert_file) +
                      ": missing while its other half exists; --force makes a new keystore");
  }
  Key key = new_key();
  const Name name = make_name({{"CN", "amsys " + kind + " CA"}, {"O", "amsys"}});
  Cert cert = make_cert(key.get(), name.get(), nullptr, nullptr, true, v.from, kCaDays);
  write_file(key_file, key_pem(key.get()), 0600);
  write_file(cert_file, cert_pem(cert.get()), 0644);
  made = true;
  return Ca{std::move(cert), std::move(key)};
}

// Where an identity's participants go in the order of GUID prefixes: Cyclone DDS below 0xc0...,
// Fast DDS from it.
bool wants_upper_half(Vendor vendor) {
  return vendor == Vendor::fastdds;
}

struct Made {
  std::string identity;
  Vendor vendor;
  std::string prefix;  // first 6 bytes of the GUID prefix, hex
  std::string subject;
  std::string state;  // made, kept, rotated
};

// An identity's certificate and key for one vendor: the subject carries a nonce, counted up until
// the GUID prefix both vendors derive from it falls in the vendor's half.
Made identity(const Options& o, const Identity& id, Vendor vendor, const Ca& identity_ca,
              const Validity& v) {
  const std::string dir = transport::identity_folder(o.keystore, id.name, vendor);
  const std::string cert_file = dir + "/cert.pem", key_file = dir + "/key.pem";
  const std::string vendor_text(transport::vendor_name(vendor));
  const bool rotate = std::find(o.rotate.begin(), o.rotate.end(), id.name) != o.rotate.end();
  Made m{id.name, vendor, "", "", "kept"};
  if (!rotate && exists(cert_file) && exists(key_file)) {
    const Cert cert = read_cert(cert_file);
    if (X509_verify(cert.get(), X509_get0_pubkey(identity_ca.cert.get())) != 1) {
      throw ConfigError(cert_file +
                        ": not issued by this keystore's identity CA; --force makes a new "
                        "keystore, --rotate " +
                        id.name + " a new identity");
    }
    m.subject = rfc2253(X509_get_subject_name(cert.get()));
    m.prefix = transport::security_guid_prefix(cert_file);
    return m;
  }
  if (!rotate && (exists(cert_file) || exists(key_file))) {
    throw ConfigError((exists(cert_file) ? key_file : cert_file) +
                      ": missing while its other half exists; --rotate " + id.name +
                      " makes a new identity");
  }
  make_dir(dir);
  for (int nonce = 0;; ++nonce) {
    const Name name = make_name({{"CN", "amsys " + id.name},
                                 {"OU", vendor_text + " " + std::to_string(nonce)},
                                 {"O", "amsys"}});
    if (upper_half(name.get()) != wants_upper_half(vendor)) continue;
    Key key = new_key();
    Cert cert = make_cert(key.get(), name.get(), identity_ca.cert.get(), identity_ca.key.get(),
                          false, v.from, v.days);
    write_file(key_file, key_pem(key.get()), 0600);
    write_file(cert_file, cert_pem(cert.get()), 0644);
    m.subject = rfc2253(name.get());
    break;
  }
  m.prefix = transport::security_guid_prefix(cert_file);
  m.state = rotate ? "rotated" : "made";
  return m;
}

// Signs `xml` into `signed_file` unless the same text was signed there before (re-running
// changes nothing); `xml_file` keeps the readable text beside it.
bool sign_if_changed(const std::string& xml, const std::string& xml_file,
                     const std::string& signed_file, const Ca& permissions_ca, bool force) {
  if (!force && exists(signed_file) && exists(xml_file) && read_text(xml_file) == xml) {
    return false;
  }
  write_file(xml_file, xml, 0644);
  write_file(signed_file, smime_sign(xml, permissions_ca.cert.get(), permissions_ca.key.get()),
             0644);
  return true;
}

std::time_t parse_day(const std::string& text) {
  std::tm tm{};
  int y = 0, mo = 0, d = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2d", &y, &mo, &d) != 3 || mo < 1 || mo > 12 || d < 1 ||
      d > 31) {
    throw UsageError("--valid-from '" + text + "': expected YYYY-MM-DD");
  }
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  return timegm(&tm);
}

void apply_domains(const std::string& text, Policy& p) {
  if (text.empty()) return;
  int lo = 0, hi = 0;
  char dash = 0;
  const int n = std::sscanf(text.c_str(), "%d%c%d", &lo, &dash, &hi);
  if (n == 1) hi = lo;
  if (!(n == 1 || (n == 3 && dash == '-')) || lo < 0 || hi < lo || hi > kMaxSecureDomainId) {
    throw UsageError("--domains '" + text +
                     "': expected ID or MIN-MAX within 0-230 (Cyclone DDS refuses higher ids)");
  }
  p.domain_min = lo;
  p.domain_max = hi;
}

int run(const Options& o) {
  Policy policy = load_policy(o.policy);
  apply_domains(o.domains, policy);
  for (const std::string& r : o.rotate) {
    bool known = false;
    for (const Identity& id : policy.identities) known = known || id.name == r;
    if (!known) throw UsageError("--rotate " + r + ": no such identity in " + o.policy);
  }
  if (o.days <= 0) throw UsageError("--days must be positive");
  Validity v;
  // An hour back: hosts whose clocks are a little behind accept the certificates at once.
  v.from = o.valid_from.empty() ? std::time(nullptr) - 3600 : parse_day(o.valid_from);
  v.days = o.days;

  if (o.force && exists(o.keystore)) {
    for (const char* part : {"identities", "private", "identity_ca.pem", "permissions_ca.pem",
                             "governance.xml", "governance.p7s"}) {
      fs::remove_all(o.keystore + "/" + part);
    }
  }
  make_dir(o.keystore);
  make_dir(o.keystore + "/private");
  make_dir(o.keystore + "/identities");
  bool made_ca = false;
  const Ca identity_ca = ca(o.keystore, "identity", v, made_ca);
  const Ca permissions_ca = ca(o.keystore, "permissions", v, made_ca);

  const bool governance_signed =
      sign_if_changed(governance_xml(policy), o.keystore + "/governance.xml",
                      o.keystore + "/governance.p7s", permissions_ca, made_ca);
  std::vector<Made> made;
  for (const Identity& id : policy.identities) {
    for (Vendor vendor : kVendors) {
      Made m = identity(o, id, vendor, identity_ca, v);
      const std::string dir = transport::identity_folder(o.keystore, id.name, vendor);
      const Cert cert = read_cert(dir + "/cert.pem");
      const std::string xml =
          permissions_xml(policy, id, vendor, m.subject, cert_time(X509_get0_notBefore(cert.get())),
                          cert_time(X509_get0_notAfter(cert.get())));
      if (sign_if_changed(xml, dir + "/permissions.xml", dir + "/permissions.p7s", permissions_ca,
                          made_ca) &&
          m.state == "kept") {
        m.state = "permissions re-signed";
      }
      made.push_back(m);
    }
  }

  std::printf("amsys-security: keystore %s (policy %s, domains %d-%d)\n", o.keystore.c_str(),
              o.policy.c_str(), policy.domain_min, policy.domain_max);
  std::printf("  CAs %s, governance %s\n", made_ca ? "made" : "kept",
              governance_signed ? "signed" : "unchanged");
  std::printf("  %-12s %-11s %-14s %-22s %s\n", "identity", "vendor", "GUID prefix", "state",
              "subject");
  for (const Made& m : made) {
    std::printf("  %-12s %-11s %-14s %-22s %s\n", m.identity.c_str(),
                std::string(transport::vendor_name(m.vendor)).c_str(), (m.prefix + "..").c_str(),
                m.state.c_str(), m.subject.c_str());
  }
  // Every pair across vendors: the lower GUID starts the handshake, which must be Cyclone DDS.
  int pairs = 0, cyclone_starts = 0;
  std::string bad;
  for (const Made& c : made) {
    if (c.vendor != Vendor::cyclonedds) continue;
    for (const Made& f : made) {
      if (f.vendor != Vendor::fastdds) continue;
      ++pairs;
      if (c.prefix < f.prefix) {
        ++cyclone_starts;
      } else {
        bad += "  " + c.identity + " (cyclonedds) with " + f.identity + " (fastdds)\n";
      }
    }
  }
  std::printf(
      "  handshakes across vendors: the Cyclone DDS side starts %d of %d pairs (every Cyclone DDS "
      "prefix is below 0xc0, every Fast DDS prefix from 0xc0)\n",
      cyclone_starts, pairs);
  std::printf(
      "  same vendor: either side may start; both vendors complete those handshakes with "
      "their own kind\n");
  std::printf(
      "  encrypted topics (%zu): protected per submessage (metadata_protection_kind ENCRYPT); with "
      "payload protection only (data_protection_kind) a Fast DDS writer never pairs with a Cyclone "
      "DDS reader (docs/security.md, \"Across vendors\")\n",
      policy.encrypted.size());
  if (!bad.empty()) {
    std::fprintf(stderr,
                 "amsys-security: error: in these pairs the Fast DDS side would start the "
                 "handshake, which Cyclone DDS refuses (docs/security.md):\n%s",
                 bad.c_str());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Makes (or completes) a DDS Security keystore from a policy file: identity and permissions "
      "CAs, a certificate and key per identity and vendor, signed permissions and governance. "
      "Existing keys are kept; the certificate subjects make the Cyclone DDS side start every "
      "handshake across vendors. See docs/security.md.",
      "amsys-security"};
  Options o;
  util::CommonOptions common;
  app.add_option("--policy", o.policy, "policy file (deploy/security/policy.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--keystore", o.keystore, "keystore folder to make or complete")->required();
  app.add_flag("--force", o.force,
               "make a new keystore: new CAs and new keys for every identity (the old ones are "
               "deleted)");
  app.add_option("--rotate", o.rotate,
                 "make a new key and certificate for this identity (repeatable); the CAs and the "
                 "other identities stay");
  app.add_option("--days", o.days, "validity of identity certificates and permissions, days")
      ->capture_default_str();
  app.add_option("--valid-from", o.valid_from,
                 "start of validity, YYYY-MM-DD UTC (default: now, less an hour)");
  app.add_option("--domains", o.domains,
                 "domain ids to govern and grant, ID or MIN-MAX (default: the policy's)");
  util::add_log_option(app, common);
  return util::run_main(app, argc, argv, common, [&]() -> int {
    if (o.keystore.empty()) throw UsageError("--keystore: empty");
    return run(o);
  });
}
