#pragma once
// Dictionaries: INI files (`[section]`, `key = value`, `#` comments) read with Boost.Program_options.
// Every key is declared once in a Schema with its default, allowed range and a one-line description
// with units; the commented default dictionary is generated from the same declaration, so the
// documentation cannot drift from the code. Unknown keys are errors with the nearest valid key.

#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace bdem::config {

/// Allowed interval of a numeric key.
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool loInclusive = false, hiInclusive = false;
    std::string text() const; ///< e.g. "(0, inf)"
    bool contains(double v) const;
};
Range positive();
Range nonNegative();
Range atLeast(double lo);
Range closed(double lo, double hi);
Range halfOpen(double lo, double hi); ///< [lo, hi)
Range openRange(double lo, double hi);
Range any();

enum class KeyType { Real, Integer, Text, Flag, Choice };

struct Key {
    std::string name; ///< "section.key"
    KeyType type = KeyType::Real;
    std::string defaultValue;
    Range range;
    std::vector<std::string> choices;
    std::string description; ///< one line, with units in brackets
};

/// The declaration of one dictionary file.
class Schema {
public:
    /// @param file   path relative to the case directory, e.g. "system/packBedDict"
    /// @param purpose one line printed at the top of the commented default dictionary
    Schema(std::string file, std::string purpose);

    Schema& real(const std::string& name, double defaultValue, Range range, const std::string& description);
    Schema& integer(const std::string& name, long defaultValue, Range range, const std::string& description);
    Schema& text(const std::string& name, const std::string& defaultValue, const std::string& description);
    Schema& flag(const std::string& name, bool defaultValue, const std::string& description);
    Schema& choice(const std::string& name, const std::string& defaultValue, std::vector<std::string> options,
                   const std::string& description);

    const std::string& file() const { return file_; }
    const std::string& purpose() const { return purpose_; }
    const std::vector<Key>& keys() const { return keys_; }
    const Key* find(const std::string& name) const;
    /// The nearest declared key name by edit distance (for "did you mean").
    std::string nearest(const std::string& name) const;
    /// The whole dictionary with every key at its default, each preceded by its description and range.
    std::string commentedDefaults() const;

private:
    Schema& add(Key key);
    std::string file_, purpose_;
    std::vector<Key> keys_;
};

/// A fidelity preset: a plain set of keys per dictionary, in an INI file whose sections name the
/// dictionaries by their file name without folder (`[runCyclicDict]`, `[bedSection]`) and whose keys are
/// the dictionaries' own "section.key" names. A preset sits between the defaults and the case's files:
/// defaults < preset < the case's dictionary file < -set.
class Preset {
public:
    /// Read `path`. A section must be one of `knownDictionaries` (file names without folder); the keys of
    /// a section are checked when a tool reads that dictionary (Dictionary::read), because only the tool
    /// holds the declaration. Throws InputError naming the file, the section or line and what is allowed.
    static Preset read(const std::filesystem::path& path, const std::string& name,
                       const std::vector<std::string>& knownDictionaries);

    const std::string& name() const { return name_; }
    const std::filesystem::path& path() const { return path_; }
    /// "section.key" -> value of the dictionary `dictionaryFile` ("system/runCyclicDict"); empty when the
    /// preset leaves it alone.
    const std::vector<std::pair<std::string, std::string>>& valuesFor(const std::string& dictionaryFile) const;
    /// Hash of the preset file's bytes (recorded in stageInfo).
    const std::string& hash() const { return hash_; }

private:
    std::string name_, hash_ = "none";
    std::filesystem::path path_;
    std::map<std::string, std::vector<std::pair<std::string, std::string>>> sections_;
};

/// Validated values of one dictionary: the file's values over the defaults, then overrides.
class Dictionary {
public:
    /// Read `caseDir / schema.file()`. A missing file is an error unless `optional` (then all defaults).
    /// Overrides are "section.key=value" strings that apply after the file (from -set). A preset's values
    /// for this dictionary apply before the file; they also enter fileHash(), so a checkpoint notices a
    /// changed preset as it notices a changed file.
    static Dictionary read(const Schema& schema, const std::filesystem::path& caseDir,
                           const std::vector<std::string>& overrides = {}, bool optional = false,
                           const Preset* preset = nullptr);
    /// Defaults only (tests, -printDict).
    static Dictionary defaults(const Schema& schema);

    double real(const std::string& name) const;
    long integer(const std::string& name) const;
    const std::string& text(const std::string& name) const;
    bool flag(const std::string& name) const;
    /// A choice key as the value it stands for. `meaning` must name every declared option: a missing one
    /// is an internal error (whatever the current value), so no option can fall through to a default.
    template <class T>
    T choice(const std::string& name, const std::vector<std::pair<std::string, T>>& meaning) const {
        const std::string& value = text(name);
        checkChoiceMeaning(name, [&] {
            std::vector<std::string> named;
            for (const auto& entry : meaning) named.push_back(entry.first);
            return named;
        }());
        for (const auto& [option, result] : meaning)
            if (option == value) return result;
        throw std::logic_error("internal: no meaning for '" + value + "' of " + name);
    }
    /// Where a value came from: "default", "preset", "file" or "-set".
    const std::string& origin(const std::string& name) const;
    /// "section.key = value   # default" lines, for the log.
    std::string effectiveSettings() const;
    /// (key, value as given) of every key in declaration order, whatever set it (default, preset, file, -set).
    std::vector<std::pair<std::string, std::string>> values() const;
    /// FNV-1a hash (hex) of the file's bytes, or "none" when the file was absent.
    const std::string& fileHash() const { return hash_; }
    const Schema& schema() const { return *schema_; }

private:
    struct Value {
        std::string raw;
        double number = 0;
        std::string origin;
    };
    const Value& lookup(const std::string& name, KeyType type) const;
    void checkChoiceMeaning(const std::string& name, const std::vector<std::string>& named) const;
    void assign(const Key& key, const std::string& raw, const std::string& where, const std::string& origin);

    const Schema* schema_ = nullptr;
    std::map<std::string, Value> values_;
    std::string hash_ = "none";
};

/// Split "section.key=value" into name and value; throws InputError naming `where` when malformed.
std::pair<std::string, std::string> splitOverride(const std::string& text, const std::string& where);

/// Case-insensitive edit distance between two key names (for "did you mean").
std::size_t editDistance(const std::string& a, const std::string& b);

/// FNV-1a 64-bit hash of bytes, as 16 hex digits.
std::string hashBytes(const std::string& bytes);

} // namespace bdem::config
