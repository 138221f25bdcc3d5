#include "bdem/config/Dictionary.h"

#include "bdem/base/Error.h"

#include <boost/program_options.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace po = boost::program_options;

namespace bdem::config {

// ---- ranges --------------------------------------------------------------------------------------------

namespace {
std::string bound(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return formatNumber(v);
}

std::string trim(const std::string& s) {
    const auto first = s.find_first_not_of(" \t\r\n");
    if (first == std::string::npos) return "";
    const auto last = s.find_last_not_of(" \t\r\n");
    return s.substr(first, last - first + 1);
}

std::string typeName(KeyType type) {
    switch (type) {
    case KeyType::Real: return "real number";
    case KeyType::Integer: return "integer";
    case KeyType::Text: return "text";
    case KeyType::Flag: return "true or false";
    case KeyType::Choice: return "one of a list";
    }
    return "";
}

std::string joinChoices(const std::vector<std::string>& choices) {
    std::string out;
    for (std::size_t k = 0; k < choices.size(); ++k) out += (k ? ", " : "") + choices[k];
    return out;
}
} // namespace

std::size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                              std::tolower(static_cast<unsigned char>(b[j - 1]));
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
            diagonal = above;
        }
    }
    return row[b.size()];
}

std::string Range::text() const {
    return std::string(loInclusive ? "[" : "(") + bound(lo) + ", " + bound(hi) + (hiInclusive ? "]" : ")");
}
bool Range::contains(double v) const {
    return (loInclusive ? v >= lo : v > lo) && (hiInclusive ? v <= hi : v < hi);
}
Range positive() { return Range{0.0, INFINITY, false, false}; }
Range nonNegative() { return Range{0.0, INFINITY, true, false}; }
Range atLeast(double lo) { return Range{lo, INFINITY, true, false}; }
Range closed(double lo, double hi) { return Range{lo, hi, true, true}; }
Range halfOpen(double lo, double hi) { return Range{lo, hi, true, false}; }
Range openRange(double lo, double hi) { return Range{lo, hi, false, false}; }
Range any() { return Range{}; }

// ---- schema --------------------------------------------------------------------------------------------

Schema::Schema(std::string file, std::string purpose) : file_(std::move(file)), purpose_(std::move(purpose)) {}

Schema& Schema::add(Key key) {
    if (find(key.name)) throw Error("internal: key '" + key.name + "' declared twice in " + file_);
    keys_.push_back(std::move(key));
    return *this;
}

Schema& Schema::real(const std::string& name, double value, Range range, const std::string& description) {
    return add(Key{name, KeyType::Real, formatNumber(value), range, {}, description});
}
Schema& Schema::integer(const std::string& name, long value, Range range, const std::string& description) {
    return add(Key{name, KeyType::Integer, std::to_string(value), range, {}, description});
}
Schema& Schema::text(const std::string& name, const std::string& value, const std::string& description) {
    return add(Key{name, KeyType::Text, value, any(), {}, description});
}
Schema& Schema::flag(const std::string& name, bool value, const std::string& description) {
    return add(Key{name, KeyType::Flag, value ? "true" : "false", any(), {}, description});
}
Schema& Schema::choice(const std::string& name, const std::string& value, std::vector<std::string> options,
                       const std::string& description) {
    return add(Key{name, KeyType::Choice, value, any(), std::move(options), description});
}

const Key* Schema::find(const std::string& name) const {
    for (const Key& key : keys_)
        if (key.name == name) return &key;
    return nullptr;
}

std::string Schema::nearest(const std::string& name) const {
    std::string best;
    std::size_t bestDistance = SIZE_MAX;
    for (const Key& key : keys_) {
        const std::size_t d = editDistance(name, key.name);
        if (d < bestDistance) {
            bestDistance = d;
            best = key.name;
        }
    }
    return best;
}

std::string Schema::commentedDefaults() const {
    std::ostringstream out;
    out << "# " << file_ << ": " << purpose_ << "\n"
        << "# Every key is shown at its default; delete or keep the lines you do not change. SI units.\n";
    std::string section = "\x01";
    for (const Key& key : keys_) {
        const auto dot = key.name.find('.');
        const std::string keySection = dot == std::string::npos ? "" : key.name.substr(0, dot);
        const std::string shortName = dot == std::string::npos ? key.name : key.name.substr(dot + 1);
        if (keySection != section) {
            section = keySection;
            if (!section.empty()) out << "\n[" << section << "]\n";
        }
        out << "# " << key.description;
        if (key.type == KeyType::Real || key.type == KeyType::Integer) {
            if (key.range.lo != -INFINITY || key.range.hi != INFINITY) out << "; range " << key.range.text();
            if (key.type == KeyType::Integer) out << ", integer";
        } else if (key.type == KeyType::Choice) {
            out << "; one of: " << joinChoices(key.choices);
        } else if (key.type == KeyType::Flag) {
            out << "; true or false";
        }
        out << "\n" << shortName << " = " << key.defaultValue << "\n";
    }
    return out.str();
}

// ---- dictionary ----------------------------------------------------------------------------------------

std::string hashBytes(const std::string& bytes) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ull;
    }
    std::ostringstream out;
    out << std::hex << std::setw(16) << std::setfill('0') << h;
    return out.str();
}

std::pair<std::string, std::string> splitOverride(const std::string& text, const std::string& where) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0 || trim(text.substr(0, eq)).empty())
        throw InputError(where + ": '" + text + "' is not of the form section.key=value");
    return {trim(text.substr(0, eq)), trim(text.substr(eq + 1))};
}

void Dictionary::assign(const Key& key, const std::string& raw, const std::string& where, const std::string& origin) {
    Value value;
    value.raw = raw;
    value.origin = origin;
    switch (key.type) {
    case KeyType::Real:
    case KeyType::Integer: {
        double number = 0;
        const char* begin = raw.data();
        const char* end = raw.data() + raw.size();
        auto [ptr, ec] = std::from_chars(begin, end, number);
        if (ec != std::errc() || ptr != end || raw.empty() || !std::isfinite(number))
            throw InputError(where, key.name, "'" + raw + "'",
                             key.range.text() + " (a " + typeName(key.type) + "; " + key.description + ")");
        if (key.type == KeyType::Integer && std::floor(number) != number)
            throw InputError(where, key.name, raw, key.range.text() + ", an integer");
        if (!key.range.contains(number))
            throw InputError(where, key.name, raw, key.range.text() + " (" + key.description + ")");
        value.number = number;
        break;
    }
    case KeyType::Flag:
        if (raw == "true" || raw == "yes" || raw == "on" || raw == "1") value.number = 1;
        else if (raw == "false" || raw == "no" || raw == "off" || raw == "0") value.number = 0;
        else throw InputError(where, key.name, "'" + raw + "'", "true or false");
        break;
    case KeyType::Choice:
        if (std::find(key.choices.begin(), key.choices.end(), raw) == key.choices.end())
            throw InputError(where, key.name, "'" + raw + "'", "one of: " + joinChoices(key.choices));
        break;
    case KeyType::Text: break;
    }
    values_[key.name] = value;
}

Dictionary Dictionary::defaults(const Schema& schema) {
    Dictionary d;
    d.schema_ = &schema;
    for (const Key& key : schema.keys()) d.assign(key, key.defaultValue, "declaration of " + schema.file(), "default");
    return d;
}

Preset Preset::read(const std::filesystem::path& path, const std::string& name,
                    const std::vector<std::string>& knownDictionaries) {
    Preset preset;
    preset.name_ = name;
    preset.path_ = path;
    const std::string where = "preset '" + name + "' (" + path.string() + ")";
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        std::string names;
        if (path.has_parent_path() && std::filesystem::is_directory(path.parent_path()))
            for (const auto& entry : std::filesystem::directory_iterator(path.parent_path()))
                if (entry.is_regular_file()) names += " " + entry.path().filename().string();
        throw InputError(where + ": no such file" + (names.empty() ? "" : "; the presets there are:" + names));
    }
    std::stringstream buffer;
    buffer << in.rdbuf();
    preset.hash_ = hashBytes(buffer.str());
    std::istringstream lines(buffer.str());
    std::string line, section;
    int number = 0;
    while (std::getline(lines, line)) {
        ++number;
        const std::string text = trim(line.substr(0, line.find('#')));
        if (text.empty()) continue;
        const std::string at = where + " line " + std::to_string(number);
        if (text.front() == '[') {
            if (text.back() != ']') throw InputError(at + ": '" + text + "' is not a [dictionary] header");
            section = trim(text.substr(1, text.size() - 2));
            if (std::find(knownDictionaries.begin(), knownDictionaries.end(), section) == knownDictionaries.end()) {
                std::string nearest, names;
                std::size_t best = SIZE_MAX;
                for (const std::string& known : knownDictionaries) {
                    names += " " + known;
                    if (editDistance(section, known) < best) best = editDistance(section, known), nearest = known;
                }
                throw InputError(at + ": '[" + section + "]' names no dictionary" +
                                 (nearest.empty() ? "" : "; did you mean '[" + nearest + "]'?") + " (dictionaries:" +
                                 names + ")");
            }
            continue;
        }
        if (section.empty()) throw InputError(at + ": a key before the first [dictionary] header");
        auto [key, value] = splitOverride(text, at);
        if (section == "controlDict" && key == "run.preset")
            throw InputError(at + ": a preset cannot set run.preset of [controlDict]: a case selects its preset there");
        for (const auto& [seen, ignored] : preset.sections_[section])
            if (seen == key) throw InputError(at + ": key '" + key + "' of [" + section + "] is given twice");
        preset.sections_[section].emplace_back(key, value);
    }
    return preset;
}

const std::vector<std::pair<std::string, std::string>>& Preset::valuesFor(const std::string& dictionaryFile) const {
    static const std::vector<std::pair<std::string, std::string>> none;
    const auto it = sections_.find(std::filesystem::path(dictionaryFile).filename().string());
    return it == sections_.end() ? none : it->second;
}

Dictionary Dictionary::read(const Schema& schema, const std::filesystem::path& caseDir,
                            const std::vector<std::string>& overrides, bool optional, const Preset* preset) {
    Dictionary d = defaults(schema);
    std::string presetText;
    if (preset) {
        for (const auto& [name, raw] : preset->valuesFor(schema.file())) {
            const std::string where = "preset '" + preset->name() + "' (" + preset->path().string() + ") [" +
                                      std::filesystem::path(schema.file()).filename().string() + "]";
            const Key* key = schema.find(name);
            if (!key) {
                const std::string suggestion = schema.nearest(name);
                throw InputError(where + ": unknown key '" + name + "'" +
                                 (suggestion.empty() ? "" : "; did you mean '" + suggestion + "'?") + " (keys of " +
                                 schema.file() + ": the tool's -printDict)");
            }
            d.assign(*key, raw, where, "preset");
            presetText += name + "=" + raw + "\n";
        }
    }
    const std::filesystem::path path = caseDir / schema.file();
    const std::string where = schema.file();
    std::ifstream in(path, std::ios::binary);
    if (!presetText.empty()) d.hash_ = hashBytes("preset " + preset->name() + "\n" + presetText);
    if (in) {
        std::stringstream buffer;
        buffer << in.rdbuf();
        const std::string bytes = buffer.str();
        d.hash_ = hashBytes(presetText.empty() ? bytes : bytes + "\npreset " + preset->name() + "\n" + presetText);
        po::options_description description;
        for (const Key& key : schema.keys()) description.add_options()(key.name.c_str(), po::value<std::string>());
        std::istringstream stream(bytes);
        po::parsed_options parsed(nullptr);
        try {
            parsed = po::parse_config_file(stream, description, true);
        } catch (const po::error& e) {
            throw InputError(where + ": " + e.what() + " (expected '[section]' headers and 'key = value' lines)");
        }
        std::map<std::string, int> seen;
        for (const po::option& option : parsed.options) {
            if (option.unregistered) {
                const std::string suggestion = schema.nearest(option.string_key);
                throw InputError(where + ": unknown key '" + option.string_key + "'" +
                                 (suggestion.empty() ? "" : "; did you mean '" + suggestion + "'?") +
                                 " (the -printDict option of the tool lists every key)");
            }
            if (++seen[option.string_key] > 1)
                throw InputError(where + ": key '" + option.string_key + "' is given twice");
            const std::string raw = option.value.empty() ? "" : trim(option.value.front());
            d.assign(*schema.find(option.string_key), raw, where, "file");
        }
    } else if (!optional) {
        throw InputError(where + ": dictionary not found at '" + path.string() +
                         "'; create it (the tool's -printDict prints one with every key at its default)");
    }
    for (const std::string& text : overrides) {
        auto [name, raw] = splitOverride(text, "-set");
        const Key* key = schema.find(name);
        if (!key) continue; // the caller checks that every override found a dictionary
        d.assign(*key, raw, "-set " + name, "-set");
    }
    return d;
}

const Dictionary::Value& Dictionary::lookup(const std::string& name, KeyType type) const {
    const Key* key = schema_ ? schema_->find(name) : nullptr;
    if (!key || key->type != type) {
        const bool choiceAsText = key && type == KeyType::Text && key->type == KeyType::Choice;
        if (!choiceAsText) throw Error("internal: key '" + name + "' is not declared with that type in " +
                                       (schema_ ? schema_->file() : std::string("?")));
    }
    return values_.at(name);
}

double Dictionary::real(const std::string& name) const { return lookup(name, KeyType::Real).number; }
long Dictionary::integer(const std::string& name) const {
    return static_cast<long>(lookup(name, KeyType::Integer).number);
}
const std::string& Dictionary::text(const std::string& name) const { return lookup(name, KeyType::Text).raw; }
bool Dictionary::flag(const std::string& name) const { return lookup(name, KeyType::Flag).number != 0; }
const std::string& Dictionary::origin(const std::string& name) const { return values_.at(name).origin; }

void Dictionary::checkChoiceMeaning(const std::string& name, const std::vector<std::string>& named) const {
    const Key* key = schema_ ? schema_->find(name) : nullptr;
    if (!key || key->type != KeyType::Choice)
        throw std::logic_error("internal: '" + name + "' is not a choice key of " + (schema_ ? schema_->file() : "?"));
    for (const std::string& option : key->choices)
        if (std::find(named.begin(), named.end(), option) == named.end())
            throw std::logic_error("internal: option '" + option + "' of " + name + " has no meaning in the tool");
    if (named.size() != key->choices.size())
        throw std::logic_error("internal: the tool gives " + name + " an option that is not declared");
}

std::vector<std::pair<std::string, std::string>> Dictionary::values() const {
    std::vector<std::pair<std::string, std::string>> out;
    for (const Key& key : schema_->keys()) out.emplace_back(key.name, values_.at(key.name).raw);
    return out;
}

std::string Dictionary::effectiveSettings() const {
    std::ostringstream out;
    out << "  " << schema_->file() << " (hash " << hash_ << ")\n";
    for (const Key& key : schema_->keys()) {
        const Value& v = values_.at(key.name);
        out << "    " << key.name << " = " << v.raw;
        if (v.origin == "default") out << "   # default";
        else if (v.origin == "-set") out << "   # from -set";
        else if (v.origin == "preset") out << "   # from the preset";
        out << "\n";
    }
    return out.str();
}

} // namespace bdem::config
