#include "bdem/base/Error.h"

#include <charconv>
#include <cmath>

namespace bdem {

namespace {
std::string composeMessage(const std::string& where, const std::string& key, const std::string& value,
                           const std::string& allowed) {
    return where + ": '" + key + "' = " + value + " is not allowed; allowed range: " + allowed;
}

std::string boundText(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return formatNumber(v);
}
} // namespace

InputError::InputError(std::string where, std::string key, std::string value, std::string allowed)
    : Error(composeMessage(where, key, value, allowed)), where_(std::move(where)), key_(std::move(key)) {}

InputError::InputError(const std::string& message) : Error(message) {}

std::string formatNumber(double value) {
    char buffer[64];
    auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
}

void requireInRange(double value, double lo, double hi, bool loInclusive, bool hiInclusive,
                    const std::string& where, const std::string& key) {
    const bool aboveLo = loInclusive ? value >= lo : value > lo;
    const bool belowHi = hiInclusive ? value <= hi : value < hi;
    if (!(aboveLo && belowHi)) { // also rejects NaN
        std::string allowed = std::string(loInclusive ? "[" : "(") + boundText(lo) + ", " + boundText(hi) +
                              (hiInclusive ? "]" : ")");
        throw InputError(where, key, formatNumber(value), allowed);
    }
}

void requirePositive(double value, const std::string& where, const std::string& key) {
    requireInRange(value, 0.0, INFINITY, false, false, where, key);
}

void requireNonNegative(double value, const std::string& where, const std::string& key) {
    requireInRange(value, 0.0, INFINITY, true, false, where, key);
}

} // namespace bdem
