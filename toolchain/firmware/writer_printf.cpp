// Demo image's writer: newlib's printf over librdimon's semihosting (what a developer would write
// first). printf pulls in dtoa, locale tables, stdio buffers and malloc: that cost is what the budget
// image leaves out, and what comparing the two images' sizes measures.
#include <cstdio>

#include "firmware_writer.hpp"

namespace lsps::fw {

void FirmwareWriter::begin(const char* tag) noexcept { std::printf("%s", tag); }
void FirmwareWriter::value(float v) noexcept { std::printf(" %.9g", static_cast<double>(v)); }
void FirmwareWriter::integer(long v) noexcept { std::printf(" %ld", v); }
void FirmwareWriter::end() noexcept { std::printf("\n"); }

}  // namespace lsps::fw
