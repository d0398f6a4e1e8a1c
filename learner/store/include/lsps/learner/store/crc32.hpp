// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF — the zlib /
// PNG checksum), used by the rollout log records and the policy files to detect torn or damaged data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace lsps::learner::store {

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t previous = 0) noexcept;
inline std::uint32_t crc32(std::string_view bytes) noexcept { return crc32(bytes.data(), bytes.size()); }

}  // namespace lsps::learner::store
