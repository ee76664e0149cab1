#pragma once
// DDS Security for the transport (docs/live.md "DDS Security"): a keystore of our own making and
// the participant properties that load Cyclone DDS's built-in plugins (PKI-DH authentication,
// access control by signed governance and permissions documents, AES-GCM crypto), the same
// plugins ROS 2's SROS2 configures.
//
// A keystore DIR holds:
//   ca.pem, ca.key              the CA that signs identities and both documents (EC P-256)
//   identity.pem, identity.key  the identity every MASA process of this keystore presents
//   governance.xml/.p7s         unauthenticated participants refused; discovery, liveliness and
//                               data of every topic encrypted; read and write access controlled
//   permissions.xml/.p7s        the identity may publish and subscribe the MASA topics below,
//                               on every domain; everything else is denied
#include <filesystem>
#include <string>
#include <vector>

#include <dds/dds.h>

namespace masa::dds {

struct KeystoreOptions {
  std::string subject = "CN=masa,O=MASA";  // of the identity; the permissions grant names it
  int valid_days = 3650;
  // DDS topic names (rt/…) the identity may publish and subscribe; "*" patterns allowed.
  std::vector<std::string> topics{"rt/*", "rq/*", "rr/*"};
};

// Creates DIR (which must not exist or be empty) with the files above. Throws
// std::runtime_error naming what failed; nothing is left half-written (the files are made in a
// sibling folder that is renamed at the end).
void write_keystore(const std::filesystem::path& dir, const KeystoreOptions& options = {});

// Throws std::runtime_error naming the first missing file of a keystore.
void check_keystore(const std::filesystem::path& dir);

// Sets the Cyclone DDS Security properties for a participant of keystore `dir` on `qos`.
void set_security_properties(dds_qos_t* qos, const std::filesystem::path& dir);

}  // namespace masa::dds
