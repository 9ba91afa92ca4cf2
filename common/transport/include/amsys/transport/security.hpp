#pragma once
// The DDS Security material of one participant: where it lies in a keystore made by
// amsys-security, and the checks it passes before a vendor reads it (docs/security.md).
// No vendor header here; both backends set their plugin properties from SecurityFiles.

#include <optional>
#include <string>

#include "amsys/transport/transport.hpp"

namespace amsys::transport {

// Absolute paths of the six files a participant's security plugins read.
struct SecurityFiles {
  std::string identity_ca;
  std::string identity_certificate;
  std::string private_key;
  std::string permissions_ca;
  std::string governance;
  std::string permissions;
};

// KEYSTORE layout (docs/security.md, "The keystore"):
//   KEYSTORE/identity_ca.pem, permissions_ca.pem, governance.p7s    shared by every participant
//   KEYSTORE/identities/IDENTITY.VENDOR/cert.pem, key.pem, permissions.p7s
//   KEYSTORE/private/                                               the CAs' keys (stay home)
std::string identity_folder(const std::string& keystore, const std::string& identity,
                            Vendor vendor);
SecurityFiles keystore_files(const std::string& keystore, const std::string& identity,
                             Vendor vendor);

// The files of `security` for `vendor`, each checked as the vendors will: present and readable,
// the private key readable by its owner only, the certificate issued by the identity CA, valid
// now and matching the key, governance and permissions signed by the permissions CA, the
// permissions granted to this certificate's subject, valid now and for `domain`. Throws
// UsageError "FILE: reason" (exit 2) on the first problem.
SecurityFiles check_keystore(const SecurityConfig& security, Vendor vendor, int domain);

// What a backend gives its vendor: nothing without a keystore, else check_keystore's files.
std::optional<SecurityFiles> participant_security(const ParticipantConfig& config);

// The first 6 bytes (12 hex digits) of the GUID prefix both vendors give a participant with this
// certificate: 0x80 | the first 47 bits of SHA-256 over the DER encoding of its subject name
// (DDS Security 1.1, 9.3.2.1). Throws UsageError when the file is no certificate.
std::string security_guid_prefix(const std::string& certificate_file);

}  // namespace amsys::transport
