#pragma once
// Checksums that tell a damaged file from a good one before anything parses it. Not cryptographic: they
// guard against cut, flipped or zeroed bytes, not against someone forging a file.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace bdem {

/// 64-bit FNV-1a of the bytes.
std::uint64_t checksum64(std::string_view bytes);

/// Size and checksum of a file, as "<bytes> <16 hex digits>". Throws InputError when it cannot be read.
std::string fileDigest(const std::filesystem::path& file);

} // namespace bdem
