// The same ROS 2 stand-in as ros2_probe, built with Fast DDS (ROS 2's default middleware) and
// fastddsgen types (no -typeobject: no type information, docs/design.md §4.4 pitfall 3).
// Loopback only, set in code (docs/design.md §4.4: interface whitelist 127.0.0.1, no builtin
// transports, loopback locators).
//
//   fastdds_probe listen SECONDS N    print rt/theta and rt/theta_est samples; 0 once N of each
//   fastdds_probe send-freq N         publish N rt/doafrequencies samples {1000, 2000} Hz
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "DOAPubSubTypes.h"
#include "Float32PubSubTypes.h"
#include "FrequenciesPubSubTypes.h"

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

namespace {

DomainParticipant* make_participant() {
  DomainParticipantQos q;  // not get_default_participant_qos(): set everything here
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = 40;  // many participants on one host
  q.transport().user_transports.push_back(udp);
  q.transport().use_builtin_transports = false;
  Locator_t loc;
  IPLocator::setIPv4(loc, 127, 0, 0, 1);
  loc.port = 0;
  q.wire_protocol().builtin.initialPeersList.push_back(loc);
  q.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(loc);
  q.wire_protocol().default_unicast_locator_list.push_back(loc);
  q.wire_protocol().builtin.metatrafficMulticastLocatorList.clear();
  q.wire_protocol().default_multicast_locator_list.clear();
  const char* d = std::getenv("ROS_DOMAIN_ID");
  return DomainParticipantFactory::get_instance()->create_participant(d && *d ? std::atoi(d) : 0, q);
}

DataReaderQos reader_qos() {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 10;
  return q;
}

DataWriterQos writer_qos() {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 10;
  return q;
}

int listen(double seconds, int want) {
  DomainParticipant* p = make_participant();
  if (p == nullptr) return 4;
  TypeSupport tf(new std_msgs::msg::dds_::Float32_PubSubType());
  TypeSupport td(new soundloc::msg::dds_::DOA_PubSubType());
  tf.register_type(p);
  td.register_type(p);
  Topic* t1 = p->create_topic("rt/theta", tf.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* t2 = p->create_topic("rt/theta_est", td.get_type_name(), TOPIC_QOS_DEFAULT);
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  DataReader* r1 = sub->create_datareader(t1, reader_qos());
  DataReader* r2 = sub->create_datareader(t2, reader_qos());
  if (!t1 || !t2 || !r1 || !r2) return 4;
  std::printf("PROBE_READY\n");
  std::fflush(stdout);
  int n1 = 0, n2 = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end && (n1 < want || n2 < want)) {
    std_msgs::msg::dds_::Float32_ f;
    soundloc::msg::dds_::DOA_ d;
    SampleInfo info;
    while (r1->take_next_sample(&f, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::printf("theta %g\n", static_cast<double>(f.data()));
      ++n1;
    }
    while (r2->take_next_sample(&d, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::printf("theta_est n=%zu size=%u", d.doas().size(), static_cast<unsigned>(d.size()));
      for (size_t i = 0; i < d.doas().size() && i < d.confs().size(); ++i)
        std::printf(" %g/%g", static_cast<double>(d.doas()[i]), static_cast<double>(d.confs()[i]));
      std::printf(" stamp=%d.%09u frame='%s'\n", d.header().stamp().sec(), d.header().stamp().nanosec(), d.header().frame_id().c_str());
      ++n2;
    }
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return n1 >= want && n2 >= want ? 0 : 3;
}

int send_freq(int n) {
  DomainParticipant* p = make_participant();
  if (p == nullptr) return 4;
  TypeSupport tq(new soundloc::msg::dds_::Frequencies_PubSubType());
  tq.register_type(p);
  Topic* t = p->create_topic("rt/doafrequencies", tq.get_type_name(), TOPIC_QOS_DEFAULT);
  Publisher* pub = p->create_publisher(PUBLISHER_QOS_DEFAULT);
  DataWriter* w = pub->create_datawriter(t, writer_qos());
  if (!t || !w) return 4;
  bool matched = false;
  for (int i = 0; i < 1000 && !matched; ++i) {
    PublicationMatchedStatus st;
    w->get_publication_matched_status(st);
    matched = st.current_count > 0;
    if (!matched) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!matched) return 3;
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // docs/design.md §4.4 pitfall 5
  for (int i = 0; i < n; ++i) {
    soundloc::msg::dds_::Frequencies_ m;
    m.w({1000.0f, 2000.0f});
    m.size(2);
    m.header().frame_id("mic0");
    w->write(&m);
  }
  w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  std::printf("sent %d\n", n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::strcmp(argv[1], "listen") == 0) return listen(std::atof(argv[2]), std::atoi(argv[3]));
  if (argc >= 3 && std::strcmp(argv[1], "send-freq") == 0) return send_freq(std::atoi(argv[2]));
  std::fprintf(stderr, "usage: fastdds_probe listen SECONDS N | send-freq N\n");
  return 2;
}
