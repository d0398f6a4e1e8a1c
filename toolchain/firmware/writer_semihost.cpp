// Budget image's writer: formats by hand into a small stack buffer and sends each line over
// semihosting. Scalars go out as the hex of their IEEE-754 bits (exact, and no printf or dtoa).
#include <cstdint>
#include <cstring>

#include "firmware_writer.hpp"
#include "semihost.h"

namespace lsps::fw {
namespace {

// One value at a time keeps the buffer (and the stack) small; semihosting is slow but this is a test.
void put(const char* text) noexcept { lsps_fw_semihost_write0(text); }

}  // namespace

void FirmwareWriter::begin(const char* tag) noexcept { put(tag); }

void FirmwareWriter::value(float v) noexcept {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  char text[12] = {' ', '0', 'x'};
  for (int i = 0; i < 8; ++i) text[3 + i] = "0123456789abcdef"[(bits >> (28 - 4 * i)) & 0xFu];
  text[11] = '\0';
  put(text);
}

void FirmwareWriter::integer(long v) noexcept {
  char text[24];
  char* p = text + sizeof text;
  *--p = '\0';
  const bool negative = v < 0;
  unsigned long magnitude = negative ? 0ul - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
  do {
    *--p = static_cast<char>('0' + magnitude % 10);
    magnitude /= 10;
  } while (magnitude != 0);
  if (negative) *--p = '-';
  *--p = ' ';
  put(p);
}

void FirmwareWriter::end() noexcept { put("\n"); }

}  // namespace lsps::fw
