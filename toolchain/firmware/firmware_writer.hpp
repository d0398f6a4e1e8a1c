// The chip's report writer (see report.hpp). Two implementations, one per image:
// writer_semihost.cpp (budget image: no printf, float bits in hex) and writer_printf.cpp (demo image).
#pragma once

namespace lsps::fw {

struct FirmwareWriter {
  void begin(const char* tag) noexcept;
  void value(float v) noexcept;
  void integer(long v) noexcept;
  void end() noexcept;
};

}  // namespace lsps::fw
