// Expressions: the parser's precedence and errors against hand-computed values and exact messages,
// every function against its std:: formula, the emitted code (only generated names), and
// GenerateExpression on the device against the host evaluator for fixed and random expressions.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>

#include "host/core/cl.hpp"
#include "tests/reference/noise_ref.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/fixtures.hpp"
#include "volart/error.hpp"
#include "volart/expression.hpp"

using namespace volart;
using Catch::Matchers::Contains;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double F(double v) { return double(float(v)); }  // the float value of a literal

double Eval(const std::string& text, glm::dvec3 xyz = {2, 3, 5},
            glm::dvec3 uvw = {0.25, 0.5, 0.75}) {
    return Expression::Parse(text, {"a", "b"}).Evaluate(xyz, uvw, {1.5, -2.0});
}

// ---- device comparison ----

struct HostGrid {
    std::vector<float> want;        // host values as float (what a float device should produce)
    std::vector<double> tolerance;  // per voxel; negative: unstable, not compared
};

// Host values at the voxel centres, with a per-voxel tolerance from the local sensitivity: the
// largest change of the value when x y z (by 1e-5 of the coordinates' magnitude, about 100 float
// ulps) or u v w (by 1e-5) move along one axis. The device's float rounding of positions and
// intermediates is far below that move, so |device - host| <= 1e-4 (1 + |want|) + sensitivity.
// A voxel whose value jumps under the move (a discontinuity of floor, step, a comparison, a pole,
// a NaN edge) or has a relative sensitivity above 1% is marked unstable and skipped.
HostGrid HostValues(const Expression& e, const VolumeGeometry& g,
                    const std::vector<float>& params) {
    const std::vector<double> pd(params.begin(), params.end());
    HostGrid out;
    const double mag =
        1.0 + std::max({std::abs(g.origin.x), std::abs(g.origin.y), std::abs(g.origin.z),
                        std::abs(g.origin.x + g.spacing.x * g.size.x),
                        std::abs(g.origin.y + g.spacing.y * g.size.y),
                        std::abs(g.origin.z + g.spacing.z * g.size.z)});
    const double hx = 1e-5 * mag, hu = 1e-5;
    for (int k = 0; k < g.size.z; ++k)
        for (int j = 0; j < g.size.y; ++j)
            for (int i = 0; i < g.size.x; ++i) {
                const glm::dvec3 idx(i, j, k);
                const glm::dvec3 xyz = glm::dvec3(g.origin) + idx * glm::dvec3(g.spacing);
                const glm::dvec3 uvw = (idx + 0.5) / glm::dvec3(g.size);
                const double f = e.Evaluate(xyz, uvw, pd);
                const float ff = float(f);
                double s = 0.0;
                bool stable = true;
                for (int axis = 0; axis < 3 && stable; ++axis)
                    for (double sign : {-1.0, 1.0}) {
                        glm::dvec3 dx(0.0), du(0.0);
                        dx[axis] = sign * hx;
                        du[axis] = sign * hu;
                        for (const double q :
                             {e.Evaluate(xyz + dx, uvw, pd), e.Evaluate(xyz, uvw + du, pd)}) {
                            const float qf = float(q);
                            if (std::isfinite(ff) != std::isfinite(qf) ||
                                std::isnan(ff) != std::isnan(qf) || (std::isinf(ff) && ff != qf)) {
                                stable = false;
                            } else if (std::isfinite(ff)) {
                                s = std::max(s, std::abs(q - f));
                            }
                        }
                    }
                if (stable && std::isfinite(ff) && s > 0.01 * (1.0 + std::abs(f))) stable = false;
                out.want.push_back(ff);
                out.tolerance.push_back(stable ? 1e-4 * (1.0 + std::abs(f)) + s : -1.0);
            }
    return out;
}

struct DeviceCheck {
    std::size_t compared = 0;
    std::size_t unstable = 0;
    std::size_t bad = 0;
    std::string first_bad;
};

DeviceCheck CheckOnDevice(const Expression& e, const VolumeGeometry& g,
                          const std::vector<float>& params = {}) {
    Volume v(test::TestContext(), g);
    GenerateExpression(v, e, params, "field");
    const std::vector<float> got = v.Download("field");
    const HostGrid host = HostValues(e, g, params);
    DeviceCheck c;
    for (std::size_t i = 0; i < got.size(); ++i) {
        if (host.tolerance[i] < 0) {
            ++c.unstable;
            continue;
        }
        ++c.compared;
        const float w = host.want[i], d = got[i];
        bool ok;
        if (std::isnan(w) || std::isnan(d))
            ok = std::isnan(w) && std::isnan(d);
        else if (std::isinf(w) || std::isinf(d))
            ok = w == d;
        else
            ok = std::abs(double(d) - double(w)) <= host.tolerance[i];
        if (!ok && c.bad++ == 0) {
            std::ostringstream s;
            s.precision(9);
            s << "voxel " << i << ": device " << d << ", host " << w << ", tolerance "
              << host.tolerance[i];
            c.first_bad = s.str();
        }
    }
    return c;
}

VolumeGeometry RandomGeometry(std::mt19937& rng, glm::ivec3 size) {
    std::uniform_real_distribution<float> sp(0.3f, 1.7f), o(-6.0f, 6.0f);
    VolumeGeometry g;
    g.size = size;
    g.spacing = {sp(rng), sp(rng), sp(rng)};
    g.origin = {o(rng), o(rng), o(rng)};
    return g;
}

// A small random expression generator over every operator and function. Arguments of functions
// that blow up are tamed (exp of a clamp, pow of small exponents, divisions by 0.5 + |h|) so that
// most voxels are far from float overflow, and periodic functions (sin, cos, tan, fract, mod) see
// arguments within +-50: of a value near 1e6 float keeps no digits a period can show, so device
// and host would disagree by design. Discontinuities are left in and handled by the sensitivity
// check above.
class RandomExpression {
  public:
    explicit RandomExpression(std::mt19937& rng) : rng_(rng) {}

    std::string Make(int depth) {
        if (depth == 0) return Leaf();
        const std::string a = Make(depth - 1), b = Make(depth - 1);
        switch (Pick(36)) {
            case 0:
                return "(" + a + " + " + b + ")";
            case 1:
                return "(" + a + " - " + b + ")";
            case 2:
                return "(" + a + " * " + b + ")";
            case 3:
                return "(" + a + " / (0.5 + abs(" + b + ")))";
            case 4:
                return "-" + a;
            case 5:
                return "(" + a + ")^" + std::to_string(1 + Pick(3));
            case 6:
                return "abs(" + a + ")^0.5";
            case 7:
                return "(" + a + " < " + b + ")";
            case 8:
                return "(" + a + " >= " + b + " ? " + a + " : " + b + ")";
            case 9:
                return "(" + a + " == " + a + ")";
            case 10:
                return "(" + a + " != " + b + ") * 2";
            case 11:
                return "sin(" + Tame(a) + ")";
            case 12:
                return "cos(" + Tame(a) + ")";
            case 13:
                return "tan(" + Tame(a) + " * 0.1)";
            case 14:
                // Scaled, as acos below: asin(sin(t)) is t only to rounding, and where t is an
                // integer on a plateau (a saturated smoothstep) a ceil after it fell either way on
                // host and device, out of reach of the test's perturbation (seed 2047064142).
                return "asin(sin(" + Tame(a) + ") * 0.9)";
            case 15:
                return "acos(cos(" + Tame(a) + ") * 0.9)";
            case 16:
                return "atan(" + a + ")";
            case 17:
                return "atan2(" + a + ", " + b + ")";
            case 18:
                return "exp(clamp(" + a + ", -4, 4))";
            case 19:
                return "log(abs(" + a + ") + 0.25)";
            case 20:
                return "pow(abs(" + a + "), 1.5)";
            case 21:
                return "sqrt(" + a + ")";
            case 22:
                return "floor(" + a + ")";
            case 23:
                return "ceil(" + a + ")";
            case 24:
                return "fract(" + Tame(a) + ")";
            case 25:
                return "mod(" + Tame(a) + ", 0.5 + abs(" + b + "))";
            case 26:
                return "min(" + a + ", " + b + ")";
            case 27:
                return "max(" + a + ", " + b + ")";
            case 28:
                return "clamp(" + a + ", -1, " + b + ")";
            case 29:
                return "mix(" + a + ", " + b + ", u)";
            case 30:
                return "step(" + a + ", " + b + ")";
            case 31:
                return "smoothstep(-2, 3, " + a + ")";
            case 32:
                return "length(" + a + ", " + b + ")";
            case 33:
                return "length(" + a + ", " + b + ", " + Leaf() + ")";
            case 34:
                return "length(" + a + ")";
            default:
                return "(" + a + " <= " + b + " ? " + Leaf() + " : -" + Leaf() + ")";
        }
    }

  private:
    int Pick(int n) { return int(rng_() % unsigned(n)); }
    static std::string Tame(const std::string& a) { return "clamp(" + a + ", -50, 50)"; }
    std::string Leaf() {
        static const char* kNames[] = {"x", "y", "z", "u", "v", "w", "a", "b", "pi", "e"};
        if (Pick(4) == 0) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.4g",
                          std::uniform_real_distribution<double>(-4, 4)(rng_));
            return buf[0] == '-' ? std::string("(") + buf + ")" : buf;
        }
        return kNames[Pick(10)];
    }
    std::mt19937& rng_;
};

}  // namespace

TEST_CASE("expression precedence and associativity", "[expression]") {
    struct Case {
        const char* text;
        double want;
    };
    // x y z = 2 3 5, u v w = 0.25 0.5 0.75, a b = 1.5 -2.
    const Case cases[] = {
        {"1 + 2 * 3", 7},
        {"(1 + 2) * 3", 9},
        {"10 - 4 - 3", 3},
        {"2 * 3 / 4", 1.5},
        {"8 / 4 / 2", 1},
        {"2 ^ 3 ^ 2", 512},
        {"(2 ^ 3) ^ 2", 64},
        {"-2 ^ 2", -4},
        {"(-2) ^ 2", 4},
        {"2 ^ -1", 0.5},
        {"-x ^ 2", -4},
        {"2 ^ 3 * 2", 16},
        {"2 * 3 ^ 2", 18},
        {"-x * y", -6},
        {"2 * -3", -6},
        {"1 - -1", 2},
        {"--3", 3},
        {"+-+3", -3},
        {"1 + 2 < 4", 1},
        {"1 + 2 > 4", 0},
        {"2 * 3 == 6", 1},
        {"3 != 3", 0},
        {"3 == 3", 1},
        {"3 > 3", 0},
        {"3 < 3", 0},
        {"3 <= 3", 1},
        {"2 != 3", 1},
        {"3 >= 3", 1},
        {"3 <= 2", 0},
        {"1 + (x < y) * 10", 11},
        {"1 < 2 ? 10 : 20", 10},
        {"x > y ? 10 : 20", 20},
        {"0 ? 1 : 0 ? 2 : 3", 3},
        {"1 ? 0 ? 4 : 5 : 6", 5},
        {"0 ? 1 : 2 + 3", 5},
        {"x > 1 ? y : z", 3},
        {"a * x + b", 1},
        {"u + v + w", 1.5},
        {"x * y * z", 30},
        {"  x\t+\n y ", 5},
        {"((((x))))", 2},
        {"pi", F(std::numbers::pi)},
        {"e", F(std::numbers::e)},
        {".5 + 1e-3 + 1.5E+1 + 2.", ((0.5 + F(1e-3)) + 15) + 2},
        {"0.1", F(0.1)},
        {"3.4028234e38", F(3.4028234e38)},
        {"1/0", kInf},
        {"-1/0", -kInf},
    };
    for (const Case& c : cases) {
        INFO(c.text);
        CHECK(Eval(c.text) == c.want);
    }
    const Expression constant = Expression::Parse("2 * pi + e");
    CHECK(constant.IsConstant());
    CHECK_FALSE(Expression::Parse("0 * x").IsConstant());
    CHECK_FALSE(Expression::Parse("0 * a", {"a"}).IsConstant());
    CHECK(Expression::Parse("x", {"a", "b"}).parameters() == std::vector<std::string>{"a", "b"});
    CHECK(Expression::Parse("x + 1").text() == "x + 1");
}

TEST_CASE("expression functions match their std:: formulas", "[expression]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<double> d(-6.0, 6.0), unit(-1.0, 1.0), pos(0.01, 8.0);
    // Jumps are decided on float values, as on the device.
    const auto on_float = [](double v) { return double(float(v)); };
    const auto fract = [&](double a) { return a - std::floor(on_float(a)); };
    for (int trial = 0; trial < 200; ++trial) {
        // Parameters carry the values in, so the comparison is exact (no literal rounding).
        const double a = d(rng), b = d(rng), c = d(rng), s = unit(rng), p = pos(rng);
        const std::vector<double> params{a, b, c, s, p};
        auto ev = [&](const std::string& text) {
            return Expression::Parse(text, {"a", "b", "c", "s", "p"}).Evaluate({}, {}, params);
        };
        INFO("a " << a << ", b " << b << ", c " << c << ", s " << s << ", p " << p);
        CHECK(ev("sin(a)") == std::sin(a));
        CHECK(ev("cos(a)") == std::cos(a));
        CHECK(ev("tan(a)") == std::tan(a));
        CHECK(ev("asin(s)") == std::asin(s));
        CHECK(ev("acos(s)") == std::acos(s));
        CHECK(ev("atan(a)") == std::atan(a));
        CHECK(ev("atan2(a, b)") == std::atan2(a, b));
        CHECK(ev("exp(a)") == std::exp(a));
        CHECK(ev("log(p)") == std::log(p));
        CHECK(ev("pow(p, a)") == std::pow(p, a));
        CHECK(ev("p ^ a") == std::pow(p, a));
        CHECK(ev("sqrt(p)") == std::sqrt(p));
        CHECK(ev("abs(a)") == std::abs(a));
        CHECK(ev("floor(a)") == std::floor(on_float(a)));
        CHECK(ev("ceil(a)") == std::ceil(on_float(a)));
        CHECK(ev("fract(a)") == fract(a));
        CHECK(ev("mod(a, b)") == a - b * std::floor(on_float(a / b)));
        CHECK(ev("min(a, b)") == std::min(a, b));
        CHECK(ev("max(a, b)") == std::max(a, b));
        CHECK(ev("clamp(a, -1, 2)") == std::clamp(a, -1.0, 2.0));
        CHECK(ev("mix(a, b, s)") == a + (b - a) * s);
        CHECK(ev("step(a, b)") == (on_float(b) < on_float(a) ? 0.0 : 1.0));
        const double t = std::clamp((c - a) / (b - a), 0.0, 1.0);
        CHECK(ev("smoothstep(a, b, c)") == t * t * (3 - 2 * t));
        CHECK(ev("length(a)") == std::abs(a));
        CHECK(ev("length(a, b)") == Approx(std::hypot(a, b)).epsilon(1e-15));
        CHECK(ev("length(a, b, c)") == Approx(std::sqrt(a * a + b * b + c * c)).epsilon(1e-15));
        CHECK(ev("a < b") == (on_float(a) < on_float(b) ? 1.0 : 0.0));
        CHECK(ev("a ? b : c") == (a != 0 ? b : c));
    }
    // GLSL conventions, at hand-picked points.
    CHECK(Eval("mod(-1, 3)") == 2);
    CHECK(Eval("mod(7, -3)") == -2);
    CHECK(Eval("fract(-0.25)") == 0.75);
    CHECK(Eval("step(2, 2)") == 1);
    CHECK(Eval("step(2, 1.5)") == 0);
    CHECK(Eval("smoothstep(0, 2, 1)") == 0.5);
    CHECK(Eval("smoothstep(0, 2, 5)") == 1);
    CHECK(Eval("smoothstep(2, 0, 1.5)") == Approx(0.15625));  // reversed edges ramp down
    CHECK(Eval("clamp(5, 0, 1)") == 1);
    CHECK(Eval("length(3, 4)") == 5);
    // cos(pi) is -1 in float and a hair above it in double: the jumps see the float (the device
    // gives -1, -1, 0 and 1; seed 898920636 met the ceil in a random expression).
    CHECK(Eval("ceil(cos(pi))") == -1);
    CHECK(Eval("floor(cos(pi))") == -1);
    CHECK(Eval("fract(cos(pi))") == Approx(0.0).margin(1e-14));
    CHECK(Eval("cos(pi) <= -1") == 1);
}

TEST_CASE("expression NaN and infinity semantics", "[expression]") {
    CHECK(std::isnan(Eval("sqrt(-1)")));
    CHECK(std::isnan(Eval("sqrt(-1) + 1")));  // NaN propagates through arithmetic
    CHECK(std::isnan(Eval("sin(0/0)")));
    CHECK(std::isnan(Eval("log(-1)")));
    CHECK(Eval("log(0)") == -kInf);
    CHECK(std::isnan(Eval("asin(2)")));
    CHECK(std::isnan(Eval("(-8) ^ (1/3)")));
    CHECK(std::isnan(Eval("mod(1, 0)")));
    // Comparisons with NaN are false, except != which is true (IEEE).
    for (const char* op : {"<", "<=", ">", ">=", "=="}) {
        INFO(op);
        CHECK(Eval(std::string("sqrt(-1) ") + op + " 1") == 0);
        CHECK(Eval(std::string("1 ") + op + " sqrt(-1)") == 0);
    }
    CHECK(Eval("sqrt(-1) != sqrt(-1)") == 1);
    // A NaN condition is not 0, so ?: takes its first branch (as C does).
    CHECK(Eval("sqrt(-1) ? 1 : 2") == 1);
    // min, max and clamp ignore a NaN argument (IEEE fmin / fmax); step of NaN is 1.
    CHECK(Eval("min(sqrt(-1), 2)") == 2);
    CHECK(Eval("max(2, sqrt(-1))") == 2);
    CHECK(Eval("clamp(sqrt(-1), 0, 1)") == 0);
    CHECK(Eval("step(0, sqrt(-1))") == 1);
    CHECK(std::isnan(Eval("mix(0, 1, sqrt(-1))")));
    CHECK(std::isnan(Eval("length(3, sqrt(-1))")));
}

TEST_CASE("expression errors give the column and the problem", "[error]") {
    struct Case {
        const char* text;
        const char* message;
    };
    const Case cases[] = {
        {"0.5 + 0.25 * sine(x)", "col 14: unknown function 'sine'"},
        {"", "col 1: empty expression"},
        {"   ", "col 1: empty expression"},
        {"clamp(x, 0)", "col 1: function 'clamp' takes 3 arguments, got 2"},
        {"1 + length()", "col 5: function 'length' takes 1 to 3 arguments, got 0"},
        {"length(x, y, z, 1)", "col 1: function 'length' takes 1 to 3 arguments, got 4"},
        {"2*sin(x, y)", "col 3: function 'sin' takes 1 argument, got 2"},
        {"atan2(y)", "col 1: function 'atan2' takes 2 arguments, got 1"},
        {"1 +",
         "col 4: expected a number, a name, a function call or '(', found the end of the "
         "expression"},
        {"1 + * 2", "col 5: expected a number, a name, a function call or '(', found '*'"},
        {"(x + 1",
         "col 7: expected ')' to close the '(' at col 1, found the end of the expression"},
        {"x y", "col 3: expected an operator or the end of the expression, found 'y'"},
        {"x 2", "col 3: expected an operator or the end of the expression, found number '2'"},
        {"x)", "col 2: unmatched ')'"},
        {"1 < 2 < 3",
         "col 7: comparisons do not chain: put '<' (col 3) or this '<' in parentheses"},
        {"x ? 1",
         "col 6: expected ':' to go with the '?' at col 3, found the end of the expression"},
        {"sin(x y)", "col 7: expected ',' or ')' in the arguments of 'sin', found 'y'"},
        {"sin(x,",
         "col 7: expected a number, a name, a function call or '(', found the end of the "
         "expression"},
        {"1e39", "col 1: number '1e39' is out of float range (1.2e-38 to 3.4e38, or 0)"},
        {"x + 1e-50", "col 5: number '1e-50' is out of float range (1.2e-38 to 3.4e38, or 0)"},
        {"2 + 1e", "col 7: expected the digits of the exponent of '1e'"},
        {"2 + 1e+", "col 8: expected the digits of the exponent of '1e+'"},
        {"1.5.2", "col 4: unexpected '.' after number '1.5'"},
        {"2x", "col 2: unexpected 'x' after number '2'"},
        {"x = 1", "col 3: unexpected '=' (write '==' to compare)"},
        {"!x", "col 1: unexpected '!' (only '!=' is an operator)"},
        {"x # 1", "col 3: unexpected character '#'"},
        {"x + \xc3\xa9", "col 5: unexpected character byte 0xc3"},
        {"sin + 1", "col 1: 'sin' is a function: call it as sin(...)"},
        {"x(1)", "col 1: 'x' is not a function"},
        {"a(1)", "col 1: 'a' is not a function"},
        {"fbm(x, y, z, x)",
         "col 14: the octaves of 'fbm' must be a constant integer from 1 to 16 (it depends on "
         "coordinates or parameters)"},
        {"fbm(x, y, z, a)",
         "col 14: the octaves of 'fbm' must be a constant integer from 1 to 16 (it depends on "
         "coordinates or parameters)"},
        {"fbm(x, y, z, 17)",
         "col 14: the octaves of 'fbm' must be a constant integer from 1 to 16, got 17"},
        {"turbulence(x, y, z,  2.5)",
         "col 22: the octaves of 'turbulence' must be a constant integer from 1 to 16, got 2.5"},
        {"turbulence(x, y, z, 1 - 1)",
         "col 21: the octaves of 'turbulence' must be a constant integer from 1 to 16, got 0"},
        {"fbm(x, y)", "col 1: function 'fbm' takes 3 to 6 arguments, got 2"},
        {"noise(x, y, z, 1)", "col 1: function 'noise' takes 3 arguments, got 4"},
        {"bias(x)", "col 1: function 'bias' takes 2 arguments, got 1"},
        {"x; } __kernel void evil(", "col 2: unexpected character ';'"},
    };
    for (const Case& c : cases) {
        INFO("expression: " << c.text);
        CHECK_THROWS_AS(Expression::Parse(c.text, {"a"}), InvalidArgument);
        CHECK_THROWS_WITH(Expression::Parse(c.text, {"a"}), Equals(c.message));
    }
    CHECK_THROWS_WITH(Expression::Parse("x + q", {"a"}),
                      Equals("col 5: unknown name 'q' (known names: x, y, z, u, v, w, pi, e, a)"));
    CHECK_THROWS_WITH(Expression::Parse("evil"), StartsWith("col 1: unknown name 'evil'"));
    // Octaves as a constant expression are fine.
    CHECK_NOTHROW(Expression::Parse("fbm(x, y, z, 2 * 3) + turbulence(x, y, z, 16, 2, 0.5)"));
    // Nesting: 200 levels parse, deeper is an error (no stack overflow).
    const std::string ok = std::string(190, '(') + "x" + std::string(190, ')');
    CHECK_NOTHROW(Expression::Parse(ok));
    const std::string deep = std::string(5000, '(') + "x" + std::string(5000, ')');
    CHECK_THROWS_WITH(Expression::Parse(deep), Contains("nested too deeply"));
    std::string powers = "2";
    for (int i = 0; i < 5000; ++i) powers += "^2";
    CHECK_THROWS_WITH(Expression::Parse(powers), Contains("nested too deeply"));
    CHECK(Expression::Parse(std::string(5001, '-') + "x").Evaluate({2, 0, 0}, {}) == -2);
    // Size: 10000 terms and operations parse, more is an error (a 100 KB sum held the device
    // compiler for minutes).
    auto sum = [](int terms) {
        std::string text = "x";
        for (int i = 1; i < terms; ++i) text += "+x";
        return text;
    };
    CHECK(Expression::Parse(sum(5000)).Evaluate({1, 0, 0}, {}) == 5000);
    CHECK_THROWS_WITH(Expression::Parse(sum(5001)),
                      Contains("expression too large (more than 10000 terms and operations)"));
    CHECK_THROWS_AS(Expression::Parse(sum(50000)), InvalidArgument);
}

TEST_CASE("expression parameter lists and host calls are checked", "[error]") {
    CHECK_THROWS_WITH(Expression::Parse("1", {"x"}), Contains("'x' is a reserved name"));
    CHECK_THROWS_WITH(Expression::Parse("1", {"sin"}), Contains("'sin' is a reserved name"));
    CHECK_THROWS_WITH(Expression::Parse("1", {"pi"}), Contains("reserved"));
    CHECK_THROWS_WITH(Expression::Parse("1", {"a", "a"}), Contains("'a' is given twice"));
    CHECK_THROWS_WITH(Expression::Parse("1", {"1a"}), Contains("'1a' is not a name"));
    CHECK_THROWS_WITH(Expression::Parse("1", {"a;b"}), Contains("not a name"));
    CHECK_THROWS_WITH(Expression::Parse("1", {""}), Contains("not a name"));
    const Expression e = Expression::Parse("a * x", {"a"});
    CHECK_THROWS_WITH(e.Evaluate({}, {}, {}), Contains("takes 1 parameters, got 0"));
    CHECK_THROWS_AS(e.ToOpenCL("f(x)"), InvalidArgument);
    CHECK_THROWS_AS(e.ToOpenCL(""), InvalidArgument);
    CHECK_THROWS_AS(e.ToOpenCL("volart_expr_mod"), InvalidArgument);
    CHECK_THROWS_WITH(Expression::ParseList({"x", "y +"}),
                      StartsWith("component 2: col 4: expected a number"));
    CHECK_THROWS_AS(ToOpenCL(std::vector<Expression>{}, "f"), InvalidArgument);
    CHECK_THROWS_WITH(ToOpenCL({Expression::Parse("x", {"a"}), Expression::Parse("y")}, "f"),
                      Contains("component 2 has other parameters"));
    Volume v(test::TestContext(), VolumeGeometry{});
    CHECK_THROWS_WITH(GenerateExpression(v, e, {}),
                      Contains("takes 1 parameter values (a), got 0"));
    CHECK_THROWS_WITH(GenerateExpression(v, e, {1.0f, 2.0f}), Contains("got 2"));
    CHECK_THROWS_WITH(GenerateExpression(v, e, {std::numeric_limits<float>::infinity()}),
                      Contains("'a' is not finite"));
    CHECK_FALSE(v.HasChannel("geo"));  // nothing was allocated before the checks
}

TEST_CASE("user text never reaches the kernel", "[error]") {
    // Injection attempts are parse errors, never code.
    for (const char* text :
         {"x; } __kernel void evil(", "x /* comment */", "x // c", "x\n#define y", "params[3]",
          "p.x", "x, y", "{x}", "\"x\"", "x @ y", "x & y"}) {
        INFO(text);
        CHECK_THROWS_AS(Expression::Parse(text), InvalidArgument);
    }
    // Identifiers of the emitted code are only generated names, OpenCL built-ins and keywords:
    // parameters become params[i], so a parameter's name never appears.
    const Expression e = Expression::Parse(
        "secret_name * sin(x) + smoothstep(0, 1, u) ^ 2 - mod(y, 3) / max(z, w) + (v < 0.5 ? "
        "atan2(x, y) : length(x, y, z)) + fract(pi * e) + mix(1, 2, clamp(x, 0, 1)) + step(1, v)",
        {"other", "secret_name"});
    const std::string code = e.ToOpenCL("generated_fn");
    CHECK(code.find("secret_name") == std::string::npos);
    CHECK(code.find("params[1]") != std::string::npos);
    const std::set<std::string> allowed{
        "ifndef", "define", "endif", "inline", "float", "float3", "return", "const", "__global",
        "generated_fn", "p", "uvw", "params", "floor", "fmin", "fmax", "sin", "pow", "atan2",
        "sqrt", "f", "x", "y", "z", "e", "VOLART_EXPRESSION_HELPERS", "a", "b", "t", "lo", "hi",
        "edge", "e0", "e1",
        // the forced-inlining macro of the helpers
        "VOLART_INLINE", "if", "defined", "else", "__clang__", "__attribute__", "always_inline",
        // the sin and cos helpers: rounding and locals
        "__has_builtin", "__builtin_rintf", "VOLART_EXPR_RINT", "rint", "int", "shift", "q", "r",
        "s", "c", "n", "v"};
    const std::regex ident("[A-Za-z_][A-Za-z0-9_]*");
    for (auto it = std::sregex_iterator(code.begin(), code.end(), ident);
         it != std::sregex_iterator(); ++it) {
        const std::string id = it->str();
        const bool generated = std::regex_match(id, std::regex("t[0-9]+|volart_expr_[a-z]+"));
        INFO("identifier '" << id << "' in:\n" << code);
        CHECK((generated || allowed.count(id)));
    }
}

TEST_CASE("noise in a kernel without noise.clh stops the build with a clear message", "[error]") {
    const std::string code = Expression::Parse("noise(x, y, z)").ToOpenCL("f");
    try {
        detail::Kernel(test::TestContext(), "model/probe", "probe_sample", {}, code);
        FAIL("the build should fail");
    } catch (const BuildError& e) {
        CHECK_THAT(e.log(), Contains("the kernel must include common/noise.clh"));
    }
}

TEST_CASE("emitted literals are exact floats", "[expression]") {
    // The emitted literal of every number is its float value exactly (shortest round trip).
    VOLART_SEEDED_RNG(rng);
    std::uniform_int_distribution<std::uint32_t> bits(0, 0x7f7fffffu);
    for (int i = 0; i < 200; ++i) {
        std::uint32_t b = bits(rng);
        if (b < 0x00800000u) b += 0x00800000u;  // normal floats
        float f;
        std::memcpy(&f, &b, sizeof f);
        char text[64];
        std::snprintf(text, sizeof text, "%.9g", double(f));
        const std::string code = Expression::Parse(std::string(text) + " * x").ToOpenCL("g");
        std::smatch m;
        REQUIRE(std::regex_search(code, m, std::regex("= ([0-9.e+-]+)f \\* p\\.x")));
        INFO(text << " -> " << m[1].str());
        CHECK(std::strtof(m[1].str().c_str(), nullptr) == f);
        CHECK(Expression::Parse(text).Evaluate({}, {}) == double(f));
    }
}

TEST_CASE("GenerateExpression matches the host evaluator for every function", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    const char* texts[] = {
        "x + y * z - u / (1 + v) + w",
        "-x ^ 2 + 2 ^ -y + (z * 0.5) ^ 3 ^ 0.5",
        "sin(x) * cos(y) + tan(z * 0.1)",
        "asin(u * 2 - 1) + acos(v * 2 - 1) + atan(x)",
        "atan2(y, x) + atan2(-z, 0.5)",
        "exp(u * 4) + log(abs(x) + 0.5) + sqrt(abs(y))",
        "pow(abs(x) + 1, 1.7) + pow(-2, 3)",
        "abs(x) + floor(y * 0.7) + ceil(z * 0.3) + fract(x * 0.37)",
        "mod(x, 2.5) + mod(-y, 1.3) + mod(z, -0.7)",
        "min(x, y) + max(y, z) + clamp(z, -1, 2)",
        "mix(x, y, u) + step(0, x) + step(y, 2)",
        "smoothstep(-3, 3, x) + smoothstep(3, -3, y)",
        "length(x) + length(x, y) + length(x, y, z)",
        "(x < y) + 2 * (y <= z) + 4 * (z > x) + 8 * (x >= 0) + 16 * (u == u) + 32 * (v != 0.3)",
        "x > 0 ? (y > 0 ? 1 : 2) : z > 0 ? 3 : 4",
        "sqrt(x)",                              // NaN where x < 0
        "ceil(cos(pi)) + 2 * (cos(pi) <= -1)",  // float rounds cos(pi) onto the jumps
        "1 / (x - x)",
        "pi * e",
        "7",
        "u * 100 + v * 10 + w",
    };
    const glm::ivec3 sizes[] = {{1, 1, 1}, {13, 7, 5}, {3, 17, 2}};
    for (const glm::ivec3 size : sizes) {
        const VolumeGeometry g = RandomGeometry(rng, size);
        for (const char* text : texts) {
            const Expression e = Expression::Parse(text);
            const DeviceCheck c = CheckOnDevice(e, g);
            INFO(text << " on " << size.x << "x" << size.y << "x" << size.z << ": " << c.first_bad);
            CHECK(c.bad == 0);
            CHECK(c.compared >= c.unstable);
        }
    }
}

TEST_CASE("GenerateExpression matches the host evaluator for random expressions", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    RandomExpression gen(rng);
    std::uniform_real_distribution<float> pd(-3.0f, 3.0f);
    const glm::ivec3 sizes[] = {{1, 1, 1}, {9, 5, 7}, {16, 3, 11}};
    std::vector<VolumeGeometry> grids;
    for (const auto size : sizes) grids.push_back(RandomGeometry(rng, size));
    int tested = 0, skipped = 0;
    for (int i = 0; i < 20; ++i) {
        const std::string text = gen.Make(2 + i % 4);
        const Expression e = Expression::Parse(text, {"a", "b"});
        const std::vector<float> params{pd(rng), pd(rng)};
        DeviceCheck total;
        for (const auto& g : grids) {
            const DeviceCheck c = CheckOnDevice(e, g, params);
            if (total.bad == 0) total.first_bad = c.first_bad;
            total.bad += c.bad;
            total.compared += c.compared;
            total.unstable += c.unstable;
        }
        INFO(text << " with a = " << params[0] << ", b = " << params[1] << ": " << total.first_bad);
        CHECK(total.bad == 0);
        if (total.compared >= total.unstable)
            ++tested;
        else
            ++skipped;
    }
    INFO(tested << " expressions tested, " << skipped << " mostly unstable");
    CHECK(skipped * 4 <= tested);
}

TEST_CASE("GenerateExpression uses parameters and the grid's own space", "[kernel]") {
    VolumeGeometry g;
    g.size = {5, 4, 3};
    g.spacing = {0.5f, 2.0f, 0.25f};
    g.origin = {-1.0f, 10.0f, 3.0f};
    const Expression e =
        Expression::Parse("scale * x + offset + 1000 * y + 100000 * z", {"scale", "offset"});
    Volume v(test::TestContext(), g);
    v.set_transform(glm::mat4(2.0f));  // the object transform does not move x y z
    for (const std::vector<float>& params : {std::vector<float>{1.0f, 0.0f}, {3.0f, -7.5f}}) {
        GenerateExpression(v, e, params, "geo");
        std::vector<double> want;
        for (int k = 0; k < g.size.z; ++k)
            for (int j = 0; j < g.size.y; ++j)
                for (int i = 0; i < g.size.x; ++i) {
                    const double x = -1.0 + 0.5 * i, y = 10.0 + 2.0 * j, z = 3.0 + 0.25 * k;
                    want.push_back(params[0] * x + params[1] + 1000 * y + 100000 * z);
                }
        VOLART_CHECK_CLOSE(v.Download("geo"), want, (test::Tolerance{1e-3, 1e-6}));
    }
    // u v w are (index + 0.5) / size.
    const Expression uvw =
        Expression::Parse("floor(u * 5) + 10 * floor(v * 4) + 100 * floor(w * 3)");
    GenerateExpression(v, uvw, {}, "uvw");
    std::vector<double> want;
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 5; ++i) want.push_back(i + 10 * j + 100 * k);
    VOLART_CHECK_CLOSE(v.Download("uvw"), want, (test::Tolerance{0, 0}));
}

TEST_CASE("multi-variate expressions emit one vector function", "[expression]") {
    // The values are checked through expression control volumes (test_control.cpp).
    const auto list = Expression::ParseList({"x + a", "y * 2", "z - a"}, {"a"});
    CHECK(ToOpenCL(list, "control")
              .find("float3 control(float3 p, float3 uvw, __global const float* params)") !=
          std::string::npos);
    // One component is a plain float function.
    CHECK(ToOpenCL({Expression::Parse("x")}, "one").find("float one(") != std::string::npos);
    const auto four = ToOpenCL(Expression::ParseList({"x", "y", "z", "1"}), "four");
    CHECK(four.find("float4 four(") != std::string::npos);
}

TEST_CASE("HasColumnParts finds the calls on world x or u alone", "[expression]") {
    // FilterShape::rows: a work-item walks rows where such a call can be shared by its rows.
    const auto has = [](const char* text) {
        return detail::HasColumnParts(Expression::Parse(text));
    };
    CHECK(has("cos(x / 11)"));
    CHECK(has("0.75 + 0.25 * sin(z / 7) * cos(x / 11)"));
    CHECK(has("sqrt(u) * z"));
    CHECK(has("y + noise(x, 0.5, 2)"));
    CHECK_FALSE(has("sin(x / 7 + y)"));  // the call reads y too
    CHECK_FALSE(has("sin(z) * x"));      // the product with x holds a call on z
    CHECK_FALSE(has("x * x + u"));       // no call
    CHECK_FALSE(has("sin(3) * x"));      // a constant call
    CHECK_FALSE(has("cos(w) + sin(v)"));
}

TEST_CASE("noise functions match the reference", "[expression]") {
    VOLART_SEEDED_RNG(rng);
    std::uniform_real_distribution<double> d(-300.0, 300.0), unit(0.0, 1.0), lac(1.5, 3.0),
        gain(0.3, 0.8);
    const std::vector<std::string> names{"L", "G"};
    const Expression noise = Expression::Parse("noise(x, y, z)", names);
    const Expression fbm = Expression::Parse("fbm(x, y, z)", names);
    const Expression fbm6 = Expression::Parse("fbm(x, y, z, 6, L, G)", names);
    const Expression turb = Expression::Parse("turbulence(x, y, z)", names);
    const Expression turb3 = Expression::Parse("turbulence(x, y, z, 3, L, G)", names);
    const Expression bias = Expression::Parse("bias(u, v)", names);
    const Expression gain_e = Expression::Parse("gain(u, v)", names);
    CHECK(noise.UsesNoise());
    CHECK(bias.UsesNoise());
    CHECK_FALSE(Expression::Parse("sin(x)").UsesNoise());
    // The double sums at explicit lacunarity and gain (ref::Fbm rounds its octave points to float
    // as the device does; the host evaluator stays in double).
    auto octaves = [](glm::dvec3 p, int n, double l, double g, bool absolute) {
        double sum = 0;
        for (int i = 0; i < n; ++i) {
            const double v =
                ref::Noise(p.x * std::pow(l, i), p.y * std::pow(l, i), p.z * std::pow(l, i));
            sum += std::pow(g, i) * (absolute ? std::abs(v) : v);
        }
        return sum;
    };
    for (int i = 0; i < 300; ++i) {
        // Float points: with the default lacunarity 2 the float octave points of ref::Fbm are
        // exact.
        const glm::dvec3 p(F(d(rng)), F(d(rng)), F(d(rng)));
        const std::vector<double> params{lac(rng), gain(rng)};
        INFO("p " << p.x << " " << p.y << " " << p.z << ", L " << params[0] << ", G " << params[1]);
        const double tol = 1e-12;
        CHECK(noise.Evaluate(p, {}, params) == Approx(ref::Noise(p.x, p.y, p.z)).margin(tol));
        CHECK(fbm.Evaluate(p, {}, params) ==
              Approx(ref::Fbm(float(p.x), float(p.y), float(p.z), 4, 2, 0.5)).margin(tol));
        CHECK(turb.Evaluate(p, {}, params) ==
              Approx(ref::Turbulence(float(p.x), float(p.y), float(p.z), 4, 2, 0.5)).margin(tol));
        CHECK(fbm6.Evaluate(p, {}, params) ==
              Approx(octaves(p, 6, params[0], params[1], false)).margin(1e-9));
        CHECK(turb3.Evaluate(p, {}, params) ==
              Approx(octaves(p, 3, params[0], params[1], true)).margin(1e-9));
        const double b = unit(rng), t = unit(rng);
        CHECK(bias.Evaluate({}, {b, t, 0}, params) == Approx(ref::Bias(b, t)).margin(tol));
        CHECK(gain_e.Evaluate({}, {b, t, 0}, params) == Approx(ref::Gain(b, t)).margin(tol));
    }
    // Lattice points are 0, and the documented edges of bias and gain.
    CHECK(noise.Evaluate({3, -7, 260}, {}, {1, 1}) == 0.0);
    for (const glm::dvec3 bt :
         {glm::dvec3(0, 0.3, 0), glm::dvec3(1, 0.3, 0), glm::dvec3(0.3, 0, 0),
          glm::dvec3(0.3, 1, 0), glm::dvec3(0.3, -2, 0), glm::dvec3(0.3, 5, 0),
          glm::dvec3(-0.1, 0.5, 0), glm::dvec3(1.5, 0.5, 0)}) {
        INFO("b " << bt.x << ", t " << bt.y);
        const double want_b = ref::Bias(bt.x, bt.y), want_g = ref::Gain(bt.x, bt.y);
        const double got_b = bias.Evaluate({}, bt, {1, 1}), got_g = gain_e.Evaluate({}, bt, {1, 1});
        CHECK((std::isnan(want_b) ? std::isnan(got_b) : got_b == want_b));
        CHECK((std::isnan(want_g) ? std::isnan(got_g) : got_g == want_g));
    }
    CHECK(std::isnan(Eval("noise(1/0, 0, 0)")));
    CHECK(std::isnan(Eval("bias(0.5, sqrt(-1))")));
}

TEST_CASE("GenerateExpression evaluates the noise family like the host", "[kernel]") {
    VOLART_SEEDED_RNG(rng);
    const char* texts[] = {
        "noise(x, y, z)",
        "fbm(x * 0.3, y * 0.3, z * 0.3)",
        "fbm(x, y, z, 6, a, b)",
        "turbulence(x, y, z, 2 * 4)",
        "turbulence(x * 0.2, y, z, 3, 2.5, b) + noise(u * 10, v * 10, w * 10)",
        "bias(u, v) + gain(w, u) * 10",
        "gain(a * 0.2, bias(b, w))",
        "bias(2, u)",                // NaN: b outside [0, 1]
        "noise(1 / (x - x), y, z)",  // NaN: a non-finite point
    };
    std::uniform_real_distribution<float> pd(0.1f, 0.9f);
    const glm::ivec3 sizes[] = {{1, 1, 1}, {17, 9, 6}};
    for (const glm::ivec3 size : sizes) {
        const VolumeGeometry g = RandomGeometry(rng, size);
        for (const char* text : texts) {
            const Expression e = Expression::Parse(text, {"a", "b"});
            const std::vector<float> params{1.5f + pd(rng), pd(rng)};
            const DeviceCheck c = CheckOnDevice(e, g, params);
            INFO(text << " on " << size.x << "x" << size.y << "x" << size.z << ": " << c.first_bad);
            CHECK(c.bad == 0);
            CHECK(c.compared >= c.unstable);
        }
    }
}
