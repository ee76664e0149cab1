// masa keystore DIR: the certificates and signed documents of DDS Security for `masa coord
// --secure DIR` and `masa agent --secure DIR` (masa/dds/security.hpp says what is inside).
#include <cstdio>

#include "command_registry.hpp"
#include "masa/dds/security.hpp"
#include "masa/runtime/agent.hpp"

namespace {

std::function<int()> add_keystore(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto o = std::make_shared<masa::dds::KeystoreOptions>();
  app.add_option("dir", *dir, "folder to create (must not exist, or be empty)")->required();
  app.add_option("--subject", o->subject, "X.509 subject of the identity the permissions grant")->capture_default_str();
  app.add_option("--days", o->valid_days, "validity of the certificates and the permissions")
      ->check(CLI::Range(1, 36500))
      ->capture_default_str();
  app.footer("Every process started with --secure DIR presents the keystore's identity; participants without it "
             "can neither join, read nor write. Keep ca.key away from the robots: it signs new identities.");
  return [dir, o] {
    try {
      masa::dds::write_keystore(*dir, *o);
    } catch (const std::runtime_error& e) {
      throw masa::rt::ConfigError(e.what());
    }
    std::printf("wrote the keystore %s (identity %s, valid %d days)\n", dir->c_str(), o->subject.c_str(), o->valid_days);
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("keystore", "make the DDS Security keystore for --secure (certificates, signed permissions)", add_keystore)
