// CandumpLog: lines in candump -l format, checked by hand and by can-utils' own parser (log2long).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lsps/hal/can/candump_log.hpp"

namespace can = lsps::hal::can;

namespace {
std::string line_of(const can::Frame& f, std::int64_t ns, const char* iface) {
  char buf[128];
  const std::size_t n = can::format_candump_line(buf, sizeof buf, f, ns, iface);
  return std::string(buf, n);
}
}  // namespace

TEST(CandumpLog, FormatsLikeCandumpL) {
  can::Frame f = can::make_frame(0x044, 5);
  const std::uint8_t d[5] = {0x2A, 0x36, 0x6C, 0x2B, 0xBA};
  for (int i = 0; i < 5; ++i) f.data[i] = d[i];
  EXPECT_EQ(line_of(f, 1436509052249713123LL, "vcan0"), "(1436509052.249713) vcan0 044#2A366C2BBA\n");
  EXPECT_EQ(line_of(can::make_frame(0x7FF, 0), 5'000'001'000LL, "can1"), "(0000000005.000001) can1 7FF#\n");
  can::Frame e = can::make_frame(0x1234567 | CAN_EFF_FLAG, 1);
  e.data[0] = 0xAB;
  EXPECT_EQ(line_of(e, 0, "vcan1"), "(0000000000.000000) vcan1 01234567#AB\n");
  EXPECT_EQ(line_of(can::make_frame(0x123 | CAN_RTR_FLAG, 4), 0, "vcan0"), "(0000000000.000000) vcan0 123#R4\n");
  can::Frame err = can::make_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, 8);
  err.data[1] = CAN_ERR_CRTL_RX_PASSIVE;
  EXPECT_EQ(line_of(err, 0, "vcan0"), "(0000000000.000000) vcan0 20000004#0010000000000000\n");
}

TEST(CandumpLog, WriterThreadOutputIsReadByLog2long) {
  const std::string path = ::testing::TempDir() + "lsps_candump_test.log";
  const char* names[2] = {"vcan0", "vcan1"};
  std::vector<can::Frame> frames;
  {
    can::CandumpLog log;
    ASSERT_EQ(log.open(path.c_str(), names, 2), nullptr);
    for (int k = 0; k < 300; ++k) {
      can::Frame f = can::make_frame(static_cast<std::uint32_t>(k % 0x7FF), static_cast<std::uint8_t>(k % 9));
      for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(k * 7 + i);
      frames.push_back(f);
      log.on_frame(k % 2, f, 1'700'000'000'000'000'000LL + k * 1000LL, k % 3 == 0);
    }
    log.close();
    EXPECT_EQ(log.written(), 300U);
    EXPECT_EQ(log.dropped(), 0U);
  }
  // log2long prints "(<sec.usec>)  <iface>  <id>   [<len>]  <b0> <b1> ... '<ascii>'" per line.
  FILE* p = ::popen(("log2long < " + path).c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[512];
  int k = 0;
  while (std::fgets(buf, sizeof buf, p) != nullptr) {
    std::istringstream in(buf);
    std::string stamp, iface, id, len;
    in >> stamp >> iface >> id >> len;
    char expected_stamp[32];
    std::snprintf(expected_stamp, sizeof expected_stamp, "(1700000000.%06d)", k);
    EXPECT_EQ(stamp, expected_stamp) << k;
    ASSERT_LT(k, 300);
    const can::Frame& f = frames[k];
    EXPECT_EQ(iface, names[k % 2]) << k;
    EXPECT_EQ(std::stoul(id, nullptr, 16), f.can_id) << k;
    EXPECT_EQ(len, "[" + std::to_string(f.len) + "]") << k;
    for (int i = 0; i < f.len; ++i) {
      std::string byte;
      in >> byte;
      EXPECT_EQ(std::stoul(byte, nullptr, 16), f.data[i]) << k << " byte " << i;
    }
    ++k;
  }
  EXPECT_EQ(::pclose(p), 0);
  EXPECT_EQ(k, 300) << "log2long read every line";
}

TEST(CandumpLog, FullQueueDropsAndCountsInsteadOfBlocking) {
  can::CandumpLog log;  // not opened: nothing drains the queue
  const can::Frame f = can::make_frame(0x10, 2);
  for (std::size_t k = 0; k < can::CandumpLog::kQueueSlots + 5; ++k) log.on_frame(0, f, 0, true);
  EXPECT_EQ(log.dropped(), 5U);
}
