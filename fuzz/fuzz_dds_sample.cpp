// DDS samples as a peer sends them: the first byte picks the message type, the rest is its
// payload (plain CDR, little endian, the encapsulation header left out). Cyclone's own check
// (normalize, as on receive) runs first; what it accepts is read into the C sample and through
// our from_c checks, which must refuse what our messages cannot hold without crashing.
#include <cstring>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "masa/dds/type_support.hpp"

namespace {
constexpr uint32_t kXcdr1 = 1;  // plain CDR: our types are final (runtime/dds/CMakeLists.txt)
size_t words(size_t bytes) { return (bytes + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& all = masa::dds::all_type_supports();
  if (size < 2 || all.empty()) return 0;  // a type byte and at least one byte of payload
  const masa::dds::TypeSupport* ts = all[data[0] % all.size()];
  const uint32_t* ops = ts->descriptor->m_ops;
  std::vector<char> cdr(data + 1, data + size);  // normalize works in place
  uint32_t off = 0;
  if (dds_stream_normalize_data(cdr.data(), &off, static_cast<uint32_t>(cdr.size()), false, kXcdr1, ops) == nullptr) return 0;
  std::vector<std::max_align_t> sample(words(ts->descriptor->m_size));
  std::memset(sample.data(), 0, sample.size() * sizeof(std::max_align_t));
  dds_istream_t is;
  dds_istream_init(&is, static_cast<uint32_t>(cdr.size()), cdr.data(), kXcdr1);
  dds_stream_read(&is, reinterpret_cast<char*>(sample.data()), ops);
  dds_istream_fini(&is);
  std::vector<std::max_align_t> message(words(ts->message_size));
  (void)ts->from_c(sample.data(), message.data());
  dds_stream_free_sample(sample.data(), ops);
  return 0;
}
