// The one tolerance policy of the test suites: |got - want| <= abs + rel * |want| per element
// (exact when both are 0), NaN equal only to NaN. A failure reports the first bad element and the
// count.
#pragma once

#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

namespace volart::test {

struct Tolerance {
    double abs = 0.0;
    double rel = 0.0;
};

struct CompareResult {
    std::size_t bad = 0;
    std::size_t first_bad = 0;
    double max_error = 0.0;
    std::string message;
};

template <class A, class B>
CompareResult CompareArrays(const std::vector<A>& got, const std::vector<B>& want, Tolerance tol) {
    CompareResult r;
    if (got.size() != want.size()) {
        r.bad = std::max(got.size(), want.size());
        r.message = "size mismatch: got " + std::to_string(got.size()) + " elements, want " +
                    std::to_string(want.size());
        return r;
    }
    for (std::size_t i = 0; i < got.size(); ++i) {
        const double g = double(got[i]);
        const double w = double(want[i]);
        bool ok;
        if (std::isnan(w) || std::isnan(g)) {
            ok = std::isnan(w) && std::isnan(g);
        } else if (std::isinf(w) || std::isinf(g)) {
            ok = g == w;
        } else {
            const double err = std::abs(g - w);
            r.max_error = std::max(r.max_error, err);
            ok = err <= tol.abs + tol.rel * std::abs(w);
        }
        if (!ok) {
            if (r.bad == 0) r.first_bad = i;
            ++r.bad;
        }
    }
    if (r.bad) {
        std::ostringstream s;
        s.precision(9);
        s << r.bad << " of " << got.size() << " elements out of tolerance (abs " << tol.abs
          << ", rel " << tol.rel << "); first at index " << r.first_bad << ": got "
          << double(got[r.first_bad]) << ", want " << double(want[r.first_bad])
          << "; max finite error " << r.max_error;
        r.message = s.str();
    }
    return r;
}

}  // namespace volart::test

// Checks two arrays under the tolerance policy and prints the first bad element on failure.
#define VOLART_CHECK_CLOSE(got, want, tol)                                            \
    do {                                                                              \
        const auto volart_cmp_ = ::volart::test::CompareArrays((got), (want), (tol)); \
        INFO(volart_cmp_.message);                                                    \
        CHECK(volart_cmp_.bad == 0);                                                  \
    } while (0)
