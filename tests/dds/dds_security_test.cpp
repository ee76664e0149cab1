// DDS Security: participants of one keystore (masa keystore) exchange messages; a participant
// without it (ros2_probe: plain Cyclone, no security) can neither read what they publish nor
// inject /theta_est into them. Loopback only.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "live_test_support.hpp"
#include "masa/dds/security.hpp"
#include "masa/dds/transport.hpp"
#include "masa/messages/messages.hpp"

using namespace masa;
using masa::testing::Child;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

using masa::testing::wait_until;

class DdsSecurity : public ::testing::Test {
 protected:
  void SetUp() override {
    masa::testing::use_loopback_dds();
    unsetenv("MASA_DDS_SECURITY");
    root_ = fs::path(::testing::TempDir()) / ("masa-dds-security-" + std::to_string(getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

}  // namespace

TEST_F(DdsSecurity, KeystoreHoldsSignedDocumentsAndRefusesToOverwrite) {
  const fs::path keys = root_ / "keys";
  Child make({MASA_TEST_HOST, "keystore", keys.string()});
  ASSERT_EQ(make.wait(30), 0) << make.read_rest(1);
  for (const char* f : {"ca.pem", "ca.key", "identity.pem", "identity.key", "governance.xml", "governance.p7s",
                        "permissions.xml", "permissions.p7s"})
    EXPECT_TRUE(fs::is_regular_file(keys / f)) << f;
  EXPECT_EQ(fs::status(keys / "identity.key").permissions() & fs::perms::group_read, fs::perms::none);
  EXPECT_EQ(fs::status(keys).permissions() & (fs::perms::group_all | fs::perms::others_all), fs::perms::none);
  std::ifstream p7s(keys / "governance.p7s");
  const std::string text((std::istreambuf_iterator<char>(p7s)), {});
  EXPECT_THAT(text, HasSubstr("multipart/signed"));
  EXPECT_THAT(text, HasSubstr("<allow_unauthenticated_participants>false</allow_unauthenticated_participants>"));
  // A second run must not touch what is there.
  const auto before = fs::last_write_time(keys / "ca.key");
  Child again({MASA_TEST_HOST, "keystore", keys.string()});
  EXPECT_EQ(again.wait(30), 1);
  EXPECT_THAT(again.read_rest(1), HasSubstr("exists and is not an empty folder; it is left alone"));
  EXPECT_EQ(fs::last_write_time(keys / "ca.key"), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(root_), fs::directory_iterator{}), 1) << "a partial folder was left";
}

TEST_F(DdsSecurity, AMissingKeystoreFileIsNamed) {
  const fs::path keys = root_ / "keys";
  dds::write_keystore(keys);
  fs::remove(keys / "permissions.p7s");
  dds::TransportOptions o;
  o.security_dir = keys.string();
  EXPECT_THAT([&] { dds::DdsTransport t(o); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr((keys / "permissions.p7s").string() + " is missing")));
}

TEST_F(DdsSecurity, AnUnauthenticatedParticipantCanNeitherReadNorInject) {
  const fs::path keys = root_ / "keys";
  dds::write_keystore(keys);
  dds::TransportOptions o;
  o.security_dir = keys.string();
  dds::DdsTransport reader(o), writer(o);
  ASSERT_TRUE(reader.secure());
  std::atomic<int> got{0};
  std::atomic<bool> foreign{false};
  reader.add_reader("/theta_est", msg::DOA::kRosType, [&](const void* p) {
    const auto& d = *static_cast<const msg::DOA*>(p);
    if (d.size > 0 && d.doas[0] == 15.0f) ++got;
    else foreign = true;  // ros2_probe sends 30°
  });
  reader.start();
  const int wd = writer.add_writer("/theta_est", msg::DOA::kRosType);
  const int wt = writer.add_writer("/theta", msg::Float32::kRosType);
  msg::DOA d;
  d.doas = {15.0f};
  d.confs = {3.0f};
  d.size = 1;
  const msg::Float32 theta{15.0f};
  // Between holders of the keystore, messages flow.
  ASSERT_TRUE(wait_until(
      [&] {
        writer.write(wd, &d);
        return got.load() > 0;
      },
      20))
      << "secure participants did not reach each other";
  // A plain participant listening for rt/theta and rt/theta_est hears nothing while we publish.
  Child listen({ROS2_PROBE, "listen", "6", "1"});
  std::atomic<bool> publishing{true};
  std::thread pub([&] {
    while (publishing) {
      writer.write(wd, &d);
      writer.write(wt, &theta);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  const int listen_rc = listen.wait(30);
  publishing = false;
  pub.join();
  EXPECT_EQ(listen_rc, 3) << "the unauthenticated listener received:\n" << listen.read_rest(1);
  // A plain participant writing rt/theta_est never matches our reader: nothing of it arrives.
  Child inject({ROS2_PROBE, "send-doa"});
  EXPECT_EQ(inject.wait(40), 3) << inject.read_rest(1);  // 3: no reader ever matched
  EXPECT_FALSE(foreign.load());
}
