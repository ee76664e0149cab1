// The agents' message callbacks — including the model pass over each completed block — allocate
// nothing in steady state (operator new and malloc counted).
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "agent_harness.hpp"
#include "masa/enhancement/lstm_mask.hpp"

using namespace masa;

namespace {
void run(const std::string& type, enhancement::DemucsConfig c, bool streaming) {
  const bool mix = type == "demucsmix";
  test::Harness h(type, 8);
  h.set("model", test::write_model(type, type + "_alloc.safetensors", c).string());
  h.set("input_length", "0.256");
  h.set("streaming", streaming ? "true" : "false");
  h.configure();
  const size_t ch = mix ? 2 : 1;
  const auto x = test::test_signal(1024 * ch, 7);
  msg::JackAudio m;
  m.data.assign(std::span<const float>(x.data(), x.size()));
  m.size = static_cast<uint16_t>(x.size());
  for (int k = 0; k < 12; ++k) h.deliver(m);  // warm-up: three blocks, output flowing
  masa::test::start_counting_allocations();
  for (int k = 0; k < 24; ++k) h.deliver(m);  // six more blocks
  EXPECT_EQ(masa::test::stop_counting_allocations(), 0) << type << (streaming ? " streaming" : " blocks");
  EXPECT_GE(h.sink.count, 29u) << type;
}
}  // namespace

TEST(LstmMaskAllocation, CallbacksAllocateNothing) {
  for (int inputs : {1, 2}) {
    enhancement::LstmMaskConfig c;
    c.inputs = inputs;
    c.hidden = 32;
    const std::string type = inputs == 2 ? "lstmmaskmix" : "lstmmask";
    const auto path = test::scratch_dir() / (type + "_alloc.safetensors");
    nn::write_safetensors(path, enhancement::lstm_mask_random_state(c, 4), c.to_metadata());
    test::Harness h(type, 8);
    h.set("model", path.string());
    h.configure();
    const auto x = test::test_signal(1000 * static_cast<size_t>(inputs), 8);
    msg::JackAudio m;
    m.data.assign(std::span<const float>(x.data(), x.size()));
    m.size = static_cast<uint16_t>(x.size());
    for (int k = 0; k < 4; ++k) h.deliver(m);  // warm-up: output flowing
    masa::test::start_counting_allocations();
    for (int k = 0; k < 20; ++k) h.deliver(m);
    EXPECT_EQ(masa::test::stop_counting_allocations(), 0) << type;
    EXPECT_GE(h.sink.count, 20u) << type;
  }
}

TEST(DemucsAllocation, CallbacksAllocateNothing) {
  for (const bool streaming : {true, false}) {
    auto c = test::small_config();
    c.hidden = 16;
    run("demucs", c, streaming);
    auto r4 = test::small_config();
    r4.depth = 5;
    r4.resample = 4;
    run("demucs", r4, streaming);
    run("demucsmix", test::small_config(), streaming);
  }
}
