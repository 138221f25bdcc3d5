#include "bdem/ballast/Gradation.h"

#include "bdem/base/Error.h"

#include <fstream>
#include <sstream>

namespace bdem::ballast {

void SieveCurve::validate(const std::string& where) const {
    if (size.size() < 1 || passing.size() != size.size())
        throw InputError(where + ": a sieve curve needs at least one sieve with a size and a percent passing");
    for (std::size_t k = 0; k < size.size(); ++k) {
        const std::string row = "row " + std::to_string(k + 1);
        if (!(size[k] > 0)) throw InputError(where, row + " sieve size", formatNumber(size[k] * 1e3) + " mm", "(0, inf) mm");
        if (k > 0 && !(size[k] > size[k - 1]))
            throw InputError(where, row + " sieve size", formatNumber(size[k] * 1e3) + " mm",
                             "above the previous sieve (" + formatNumber(size[k - 1] * 1e3) +
                                 " mm): sizes must increase down the file");
        if (!(passing[k] >= 0 && passing[k] <= 100))
            throw InputError(where, row + " passing", formatNumber(passing[k]) + " %", "[0, 100] %");
        if (k > 0 && passing[k] < passing[k - 1])
            throw InputError(where, row + " passing", formatNumber(passing[k]) + " %",
                             "at least the previous row's " + formatNumber(passing[k - 1]) +
                                 " %: a sieve curve cannot decrease");
    }
    if (passing.back() != 100)
        throw InputError(where, "last row passing", formatNumber(passing.back()) + " %",
                         "100 %: every particle passes the largest sieve");
    if (!lower.empty() || !upper.empty()) {
        if (lower.size() != size.size() || upper.size() != size.size())
            throw InputError(where + ": give the band (lower and upper) on every row or on none");
        for (std::size_t k = 0; k < size.size(); ++k)
            if (!(lower[k] <= passing[k] && passing[k] <= upper[k]))
                throw InputError(where, "row " + std::to_string(k + 1) + " passing", formatNumber(passing[k]) + " %",
                                 "within its band [" + formatNumber(lower[k]) + ", " + formatNumber(upper[k]) + "] %");
    }
}

SieveCurve specialGradeMidline() {
    SieveCurve c;
    c.size = {0.0224, 0.0315, 0.040, 0.050, 0.063};
    c.passing = {1.5, 13.0, 47.5, 84.5, 100.0};
    c.lower = {0.0, 1.0, 30.0, 70.0, 100.0};
    c.upper = {3.0, 25.0, 65.0, 99.0, 100.0};
    return c;
}

SieveCurve readSieveCurve(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in)
        throw InputError(file.string() + ": sieve curve not found; give 'sieve size [mm],passing [%]' rows "
                         "(optionally ',lower [%],upper [%]')");
    SieveCurve c;
    std::string line;
    bool header = false;
    int lineNumber = 0;
    while (std::getline(in, line)) {
        ++lineNumber;
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        if (!header) { // the first non-comment line names the columns
            header = true;
            continue;
        }
        std::vector<double> values;
        std::stringstream fields(line);
        std::string field;
        while (std::getline(fields, field, ',')) {
            std::istringstream number(field);
            double v;
            if (!(number >> v) || !(number >> std::ws).eof())
                throw InputError(file.string() + ": line " + std::to_string(lineNumber) + ": '" + field +
                                 "' is not a number");
            values.push_back(v);
        }
        if (values.size() != 2 && values.size() != 4)
            throw InputError(file.string() + ": line " + std::to_string(lineNumber) + " has " +
                             std::to_string(values.size()) + " columns; expected 2 (size, passing) or 4 (with band)");
        c.size.push_back(values[0] * 1e-3);
        c.passing.push_back(values[1]);
        if (values.size() == 4) {
            c.lower.push_back(values[2]);
            c.upper.push_back(values[3]);
        }
    }
    c.validate(file.string());
    return c;
}

std::vector<double> achievedPassing(const SieveCurve& curve, const std::vector<double>& sieveSizes,
                                    const std::vector<double>& masses) {
    double total = 0;
    for (double m : masses) total += m;
    std::vector<double> out;
    for (double aperture : curve.size) {
        double passing = 0;
        for (std::size_t p = 0; p < sieveSizes.size(); ++p)
            if (sieveSizes[p] <= aperture) passing += masses[p];
        out.push_back(total > 0 ? 100.0 * passing / total : 0.0);
    }
    return out;
}

} // namespace bdem::ballast
