#pragma once
// Errors that carry enough context for a user to fix their input without reading the source.

#include <stdexcept>
#include <string>

namespace bdem {

/// Base of all BallastDEM errors; what() is the full, user-facing message.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad input: a parameter out of range, a malformed file, a missing key. Tools map it to exit code 1.
class InputError : public Error {
public:
    /// @param where  file or object the value came from (e.g. "material 'ballast'", "system/packBedDict")
    /// @param key    the parameter name as the user writes it
    /// @param value  the offending value as text
    /// @param allowed a human-readable allowed range or set, e.g. "(0, inf)"
    InputError(std::string where, std::string key, std::string value, std::string allowed);
    /// A free-form input error for cases that are not one bad value (e.g. a missing file).
    explicit InputError(const std::string& message);

    const std::string& where() const { return where_; }
    const std::string& key() const { return key_; }

private:
    std::string where_, key_;
};

/// A numerical failure detected while running (NaN, runaway overlap, energy growth...). Exit code 2.
class NumericalError : public Error {
public:
    using Error::Error;
};

/// A tool was asked to write a stage that exists, without -overwrite. Exit code 3.
class OverwriteRefused : public Error {
public:
    using Error::Error;
};

/// Throws InputError unless lo < value < hi (bounds exclusive when the flag says so).
void requireInRange(double value, double lo, double hi, bool loInclusive, bool hiInclusive,
                    const std::string& where, const std::string& key);
/// Throws InputError unless value > 0.
void requirePositive(double value, const std::string& where, const std::string& key);
/// Throws InputError unless value >= 0.
void requireNonNegative(double value, const std::string& where, const std::string& key);

/// Shortest round-trip text of a double, used in messages so the user sees exactly what was read.
std::string formatNumber(double value);

} // namespace bdem
