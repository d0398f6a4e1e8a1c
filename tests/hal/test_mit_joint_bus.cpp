// hal::can::MitJointBus (one interface, consecutive node ids) and counter_fields(): the set-up's
// refusals on any machine, the open's message on a kernel without CAN (this one; the VM bench opens
// it for real in test_vcan_bus.cpp), and the named counters against traffic whose counts are known
// (the socketpair bench: cycles, replies, injected malformed frames, two interfaces summed).
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>

#include "lsps/hal/can/mit_joint_bus.hpp"
#include "pair_bench.hpp"

using namespace lsps_hal_test;

namespace {

std::uint64_t field(const std::array<can::CounterField, can::kCounterFields>& f, const char* name) {
  for (const auto& x : f)
    if (std::strcmp(x.name, name) == 0) return x.value;
  ADD_FAILURE() << "no counter field " << name;
  return ~0ULL;
}

void inject(can::SeqpacketFrameSocket& s, std::uint32_t id, std::uint8_t len) {
  can::Frame f = can::make_frame(id, len);
  ASSERT_EQ(s.send(f), can::IoResult::kOk);
}

}  // namespace

TEST(MitJointBus, ABadJointMapIsRefusedBeforeAnySocketIsOpened) {
  struct Case {
    can::MitJointMap map;
    const char* says;
  };
  const Case cases[] = {
      {{0, 1, 0}, "joints must be in"},
      {{lsps::hal::kMaxJoints + 1, 1, 0}, "joints must be in"},
      {{3, 0, 0}, "node ids"},
      {{10, 250, 0}, "node ids"},                // 250 .. 259
      {{3, 1, 0x801}, "reply"},                  // not an 11-bit id (MitCodec's check)
  };
  for (const Case& c : cases) {
    can::MitJointBus b;
    const char* err = b.open("vcan0", c.map);
    ASSERT_NE(err, nullptr) << c.says;
    EXPECT_NE(std::string(err).find(c.says), std::string::npos) << err;
    EXPECT_FALSE(b.socket().is_open());
  }
  can::MitJointBus two;
  can::SocketCanBusConfig two_interfaces;
  two_interfaces.interfaces = 2;
  const char* two_err = two.open("vcan0", {3, 1, 0}, two_interfaces);
  ASSERT_NE(two_err, nullptr);
  EXPECT_NE(std::string(two_err).find("one interface only"), std::string::npos) << two_err;
  can::MitJointBus last_id;  // 255 itself is a node id
  const char* err = last_id.open("vcan0", {5, 251, 0});
  if (err != nullptr) {
    EXPECT_EQ(std::string(err).find("node ids"), std::string::npos) << err;
  }
}

TEST(MitJointBus, OpeningSaysWhyTheInterfaceCannotBeUsed) {
  can::MitJointBus b;
  const char* err = b.open("lsps-nosuch0", {3, 1, 0});
  ASSERT_NE(err, nullptr);
  if (!can::kernel_has_can()) {
    EXPECT_NE(std::string(err).find("no SocketCAN"), std::string::npos) << err;
  } else {
    EXPECT_NE(std::string(err).find("no such CAN interface"), std::string::npos) << err;
  }
  EXPECT_FALSE(b.socket().is_open());
  EXPECT_EQ(b.bus().joints(), 0) << "the bus was not initialised";
  EXPECT_EQ(b.bus().interfaces(), 0);
}

TEST(MitJointBus, CounterFieldsNameTheBussCountsOfKnownTraffic) {
  PairBenchOptions o;
  o.joints = 3;
  o.interfaces = 2;
  o.accept_all_ids = true;
  PairBench b(o);
  b.set_all(0.1, 10.0, 0.2);
  const int cycles = 7;
  for (int k = 0; k < cycles; ++k) ASSERT_EQ(b.cycle(), BusStatus::kOk);
  b.bus.write(b.cmd);
  inject(b.drive[0], 0x000, 8);                  // reply id, wrong length
  inject(b.drive[1], 0x000, 2);                  // on the second interface: wrong length
  inject(b.drive[1], 0x000 | CAN_RTR_FLAG, 0);   // remote frame
  ASSERT_EQ(b.bus.read(b.state, lsps::hal::monotonic_ns() + 200'000), BusStatus::kTimeout);

  const auto f = can::counter_fields(b.bus);
  std::set<std::string> names;
  for (const auto& x : f) {
    ASSERT_NE(x.name, nullptr);
    EXPECT_TRUE(names.insert(x.name).second) << "twice: " << x.name;
  }
  EXPECT_EQ(field(f, "cycles"), cycles + 1U);
  EXPECT_EQ(field(f, "frames_sent"), (cycles + 1U) * 3);
  EXPECT_EQ(field(f, "replies"), cycles * 3U);
  EXPECT_EQ(field(f, "wrong_length"), 2U);
  EXPECT_EQ(field(f, "remote_frames"), 1U);
  EXPECT_EQ(field(f, "malformed"), 3U);
  EXPECT_EQ(field(f, "stale_joint_cycles"), 3U);
  EXPECT_EQ(field(f, "timeout_cycles"), 1U);
  EXPECT_EQ(field(f, "unknown_id"), 0U);
  EXPECT_EQ(field(f, "error_frames"), 0U);
  EXPECT_EQ(field(f, "kernel_drops"), 0U);
  EXPECT_EQ(b.bus.interfaces(), 2);
}
