// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), the checksum of every .pcmz frame.
#pragma once

#include <cstdint>
#include <span>

namespace pcm {

// The CRC-32C of `bytes`, continuing from `crc` (0 to start): Crc32c(b, Crc32c(a)) equals the
// CRC of a followed by b. Crc32c of "123456789" is 0xE3069283.
uint32_t Crc32c(std::span<const uint8_t> bytes, uint32_t crc = 0);

}  // namespace pcm
