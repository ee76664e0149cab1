#include "masa/dds/security.hpp"

#include <dlfcn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <fstream>
#include <memory>
#include <stdexcept>
#include <unistd.h>

namespace masa::dds {

namespace fs = std::filesystem;

namespace {

const char* const kFiles[] = {"ca.pem", "identity.pem", "identity.key", "governance.p7s", "permissions.p7s"};

[[noreturn]] void ssl_fail(const std::string& what) {
  char buf[256] = "no detail";
  if (const unsigned long e = ERR_get_error()) ERR_error_string_n(e, buf, sizeof buf);
  throw std::runtime_error("keystore: " + what + " (" + buf + ")");
}

template <class T, void (*F)(T*)>
struct Free {
  void operator()(T* p) const { F(p); }
};
using Key = std::unique_ptr<EVP_PKEY, Free<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Free<X509, X509_free>>;
using Name = std::unique_ptr<X509_NAME, Free<X509_NAME, X509_NAME_free>>;
using Bio = std::unique_ptr<BIO, Free<BIO, BIO_free_all>>;
using Pkcs7 = std::unique_ptr<PKCS7, Free<PKCS7, PKCS7_free>>;

Key new_key() {
  EVP_PKEY* k = EVP_EC_gen("prime256v1");
  if (k == nullptr) ssl_fail("cannot make an EC P-256 key");
  return Key(k);
}

// "CN=masa,O=MASA" → an X.509 name with those entries, in that order.
Name name_of(const std::string& subject) {
  Name n(X509_NAME_new());
  size_t at = 0;
  while (at < subject.size()) {
    const size_t comma = subject.find(',', at);
    const std::string part = subject.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    const size_t eq = part.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == part.size())
      throw std::runtime_error("keystore: subject '" + subject + "': expected KEY=VALUE,KEY=VALUE");
    const std::string key = part.substr(0, eq), value = part.substr(eq + 1);
    if (X509_NAME_add_entry_by_txt(n.get(), key.c_str(), MBSTRING_ASC, reinterpret_cast<const unsigned char*>(value.c_str()), -1,
                                   -1, 0) != 1) {
      ssl_fail("subject '" + subject + "': bad entry '" + part + "'");
    }
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return n;
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* e = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (e == nullptr || X509_add_ext(cert, e, -1) != 1) ssl_fail(std::string("cannot add the extension ") + value);
  X509_EXTENSION_free(e);
}

// Signed by issuer (issuer == nullptr: self-signed by key).
Cert make_cert(EVP_PKEY* key, const std::string& subject, X509* issuer, EVP_PKEY* issuer_key, bool ca, int days,
               long serial) {
  Cert c(X509_new());
  X509_set_version(c.get(), 2);
  ASN1_INTEGER_set(X509_get_serialNumber(c.get()), serial);
  X509_gmtime_adj(X509_getm_notBefore(c.get()), -3600);  // an hour of slack for clocks a little behind
  X509_gmtime_adj(X509_getm_notAfter(c.get()), static_cast<long>(days) * 86400L);
  X509_set_pubkey(c.get(), key);
  const Name n = name_of(subject);
  X509_set_subject_name(c.get(), n.get());
  X509_set_issuer_name(c.get(), issuer != nullptr ? X509_get_subject_name(issuer) : n.get());
  X509* parent = issuer != nullptr ? issuer : c.get();
  add_extension(c.get(), parent, NID_basic_constraints, ca ? "critical,CA:TRUE" : "CA:FALSE");
  add_extension(c.get(), parent, NID_key_usage, ca ? "critical,keyCertSign,cRLSign,digitalSignature" : "critical,digitalSignature,keyAgreement");
  if (X509_sign(c.get(), issuer_key, EVP_sha256()) == 0) ssl_fail("cannot sign the certificate of " + subject);
  return c;
}

Bio open_out(const fs::path& p) {
  Bio b(BIO_new_file(p.c_str(), "w"));
  if (!b) ssl_fail("cannot write " + p.string());
  return b;
}

void write_cert(const fs::path& p, X509* c) {
  const Bio b = open_out(p);
  if (PEM_write_bio_X509(b.get(), c) != 1) ssl_fail("cannot write " + p.string());
}

void write_key(const fs::path& p, EVP_PKEY* k) {
  {
    const Bio b = open_out(p);
    if (PEM_write_bio_PrivateKey(b.get(), k, nullptr, nullptr, 0, nullptr, nullptr) != 1) ssl_fail("cannot write " + p.string());
  }
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("keystore: cannot write " + p.string());
}

// S/MIME, detached, text: what Cyclone's access control verifies against the permissions CA.
void sign_document(const fs::path& xml, const fs::path& p7s, X509* cert, EVP_PKEY* key) {
  const Bio in(BIO_new_file(xml.c_str(), "r"));
  if (!in) ssl_fail("cannot read " + xml.string());
  const int flags = PKCS7_DETACHED | PKCS7_STREAM | PKCS7_TEXT;
  const Pkcs7 p7(PKCS7_sign(cert, key, nullptr, in.get(), flags));
  if (!p7) ssl_fail("cannot sign " + xml.string());
  const Bio out = open_out(p7s);
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1) ssl_fail("cannot write " + p7s.string());
}

std::string xml_escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '&') r += "&amp;";
    else if (c == '<') r += "&lt;";
    else if (c == '>') r += "&gt;";
    else r += c;
  }
  return r;
}

constexpr const char* kDomains = "<domains><id_range><min>0</min><max>230</max></id_range></domains>";

std::string governance_xml() {
  return std::string(R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      )") + kDomains + R"(
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string utc(time_t t) {
  char buf[32];
  tm parts{};
  gmtime_r(&t, &parts);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &parts);
  return buf;
}

std::string permissions_xml(const KeystoreOptions& o) {
  std::string topics;
  for (const auto& t : o.topics) topics += "<topic>" + xml_escape(t) + "</topic>";
  const time_t now = time(nullptr);
  return std::string(R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="masa">
      <subject_name>)") + xml_escape(o.subject) + R"(</subject_name>
      <validity><not_before>)" + utc(now - 3600) + "</not_before><not_after>" +
         utc(now + static_cast<time_t>(o.valid_days) * 86400) + R"(</not_after></validity>
      <allow_rule>
        )" + kDomains + R"(
        <publish><topics>)" + topics + R"(</topics></publish>
        <subscribe><topics>)" + topics + R"(</topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
}

// Cyclone's plugins: beside libddsc in Debian's private folder, else found by the loader.
std::string plugin(const char* name) {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) != 0 && info.dli_fname != nullptr) {
    const fs::path lib = fs::path(info.dli_fname).parent_path();
    for (const fs::path& p : {lib / "libddsc0debian" / (std::string("lib") + name + ".so"), lib / (std::string("lib") + name + ".so")}) {
      std::error_code ec;
      if (fs::exists(p, ec)) return p.string();
    }
  }
  return name;
}

}  // namespace

void write_keystore(const fs::path& dir, const KeystoreOptions& o) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec)))
    throw std::runtime_error("keystore: " + dir.string() + " exists and is not an empty folder; it is left alone");
  if (o.valid_days < 1) throw std::runtime_error("keystore: the validity must be at least one day");
  const fs::path tmp = dir.parent_path() / (dir.filename().string() + ".partial-" + std::to_string(getpid()));
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp);
  fs::permissions(tmp, fs::perms::owner_all);  // the private keys never sit in a readable folder
  try {
    const Key ca_key = new_key(), id_key = new_key();
    const Cert ca = make_cert(ca_key.get(), "CN=MASA keystore CA,O=MASA", nullptr, ca_key.get(), true, o.valid_days, 1);
    const Cert id = make_cert(id_key.get(), o.subject, ca.get(), ca_key.get(), false, o.valid_days, 2);
    write_cert(tmp / "ca.pem", ca.get());
    write_key(tmp / "ca.key", ca_key.get());
    write_cert(tmp / "identity.pem", id.get());
    write_key(tmp / "identity.key", id_key.get());
    write_text(tmp / "governance.xml", governance_xml());
    write_text(tmp / "permissions.xml", permissions_xml(o));
    sign_document(tmp / "governance.xml", tmp / "governance.p7s", ca.get(), ca_key.get());
    sign_document(tmp / "permissions.xml", tmp / "permissions.p7s", ca.get(), ca_key.get());
    if (fs::exists(dir, ec)) fs::remove(dir);  // the empty folder
    fs::rename(tmp, dir);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

void check_keystore(const fs::path& dir) {
  for (const char* f : kFiles) {
    std::error_code ec;
    if (!fs::is_regular_file(dir / f, ec))
      throw std::runtime_error("DDS security: " + (dir / f).string() + " is missing (make a keystore with: masa keystore DIR)");
  }
}

void set_security_properties(dds_qos_t* qos, const fs::path& dir) {
  check_keystore(dir);
  const fs::path d = fs::absolute(dir);
  auto file = [&](const char* f) { return "file:" + (d / f).string(); };
  struct Plugin {
    const char *prefix, *library, *init, *finalize;
  };
  for (const Plugin& p : {Plugin{"dds.sec.auth", "dds_security_auth", "init_authentication", "finalize_authentication"},
                          Plugin{"dds.sec.crypto", "dds_security_crypto", "init_crypto", "finalize_crypto"},
                          Plugin{"dds.sec.access", "dds_security_ac", "init_access_control", "finalize_access_control"}}) {
    const std::string pre = p.prefix;
    dds_qset_prop(qos, (pre + ".library.path").c_str(), plugin(p.library).c_str());
    dds_qset_prop(qos, (pre + ".library.init").c_str(), p.init);
    dds_qset_prop(qos, (pre + ".library.finalize").c_str(), p.finalize);
  }
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", file("ca.pem").c_str());
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", file("identity.pem").c_str());
  dds_qset_prop(qos, "dds.sec.auth.private_key", file("identity.key").c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", file("ca.pem").c_str());
  dds_qset_prop(qos, "dds.sec.access.governance", file("governance.p7s").c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions", file("permissions.p7s").c_str());
}

}  // namespace masa::dds
