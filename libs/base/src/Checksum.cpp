#include "bdem/base/Checksum.h"

#include "bdem/base/Error.h"

#include <cstdio>
#include <fstream>
#include <vector>

namespace bdem {

namespace {
constexpr std::uint64_t kOffset = 14695981039346656037ull;
constexpr std::uint64_t kPrime = 1099511628211ull;

std::uint64_t mix(std::uint64_t hash, std::string_view bytes) {
    for (const char c : bytes) {
        hash ^= static_cast<unsigned char>(c);
        hash *= kPrime;
    }
    return hash;
}
} // namespace

std::uint64_t checksum64(std::string_view bytes) { return mix(kOffset, bytes); }

std::string fileDigest(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError("cannot read '" + file.string() + "'");
    std::uint64_t hash = kOffset, size = 0;
    std::vector<char> buffer(1 << 16);
    while (in) {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        const auto got = static_cast<std::size_t>(in.gcount());
        hash = mix(hash, std::string_view(buffer.data(), got));
        size += got;
    }
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
    return std::to_string(size) + " " + hex;
}

} // namespace bdem
