// Expression: the lexer, the recursive-descent parser and its checks, the host evaluator (the
// reference semantics, in double) and the OpenCL C emitter. The tree is a flat vector of nodes in
// post-order (every node after its operands), so evaluation and emission are single loops.
#include "volart/expression.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <string_view>

#include "volart/error.hpp"

namespace volart {
namespace {

enum class Op : std::uint8_t {
    kNumber,  // value
    kCoord,   // index: 0..2 x y z, 3..5 u v w
    kParam,   // index into params
    kNeg,
    kAdd,
    kSub,
    kMul,
    kDiv,
    kPow,
    kLt,
    kLe,
    kGt,
    kGe,
    kEq,
    kNe,
    kSelect,  // args: condition, if true, if false
    kCall,    // fn
};

enum class Fn : std::uint8_t {
    kSin,
    kCos,
    kTan,
    kAsin,
    kAcos,
    kAtan,
    kAtan2,
    kExp,
    kLog,
    kPow,
    kSqrt,
    kAbs,
    kFloor,
    kCeil,
    kFract,
    kMod,
    kMin,
    kMax,
    kClamp,
    kMix,
    kStep,
    kSmoothstep,
    kLength,
    kNoise,
    kFbm,
    kTurbulence,
    kBias,
    kGain,
};

struct FunctionInfo {
    std::string_view name;
    Fn fn;
    int min_args;
    int max_args;
};

constexpr std::array kFunctions{
    FunctionInfo{"sin", Fn::kSin, 1, 1},       FunctionInfo{"cos", Fn::kCos, 1, 1},
    FunctionInfo{"tan", Fn::kTan, 1, 1},       FunctionInfo{"asin", Fn::kAsin, 1, 1},
    FunctionInfo{"acos", Fn::kAcos, 1, 1},     FunctionInfo{"atan", Fn::kAtan, 1, 1},
    FunctionInfo{"atan2", Fn::kAtan2, 2, 2},   FunctionInfo{"exp", Fn::kExp, 1, 1},
    FunctionInfo{"log", Fn::kLog, 1, 1},       FunctionInfo{"pow", Fn::kPow, 2, 2},
    FunctionInfo{"sqrt", Fn::kSqrt, 1, 1},     FunctionInfo{"abs", Fn::kAbs, 1, 1},
    FunctionInfo{"floor", Fn::kFloor, 1, 1},   FunctionInfo{"ceil", Fn::kCeil, 1, 1},
    FunctionInfo{"fract", Fn::kFract, 1, 1},   FunctionInfo{"mod", Fn::kMod, 2, 2},
    FunctionInfo{"min", Fn::kMin, 2, 2},       FunctionInfo{"max", Fn::kMax, 2, 2},
    FunctionInfo{"clamp", Fn::kClamp, 3, 3},   FunctionInfo{"mix", Fn::kMix, 3, 3},
    FunctionInfo{"step", Fn::kStep, 2, 2},     FunctionInfo{"smoothstep", Fn::kSmoothstep, 3, 3},
    FunctionInfo{"length", Fn::kLength, 1, 3}, FunctionInfo{"noise", Fn::kNoise, 3, 3},
    FunctionInfo{"fbm", Fn::kFbm, 3, 6},       FunctionInfo{"turbulence", Fn::kTurbulence, 3, 6},
    FunctionInfo{"bias", Fn::kBias, 2, 2},     FunctionInfo{"gain", Fn::kGain, 2, 2},
};

// fbm and turbulence: the defaults of the optional octaves, lacunarity and gain arguments.
constexpr int kDefaultOctaves = 4;
constexpr double kDefaultLacunarity = 2.0;
constexpr double kDefaultGain = 0.5;
constexpr int kMaxOctaves = 16;
constexpr int kMaxDepth = 200;
// Terms and operations in one expression: the device compiler's time grows with them (a 100 KB sum
// held PoCL's for over a minute; 12000 took 3 s).
constexpr std::size_t kMaxNodes = 10000;

bool IsNoise(Fn fn) {
    return fn == Fn::kNoise || fn == Fn::kFbm || fn == Fn::kTurbulence || fn == Fn::kBias ||
           fn == Fn::kGain;
}

const FunctionInfo* FindFunction(std::string_view name) {
    for (const auto& f : kFunctions)
        if (f.name == name) return &f;
    return nullptr;
}

constexpr std::array<std::string_view, 6> kCoordNames{"x", "y", "z", "u", "v", "w"};

// Literals and constants take the float value the device sees.
double AsFloat(double v) { return double(float(v)); }

bool IsIdentifier(std::string_view s) {
    if (s.empty() || s.size() > 64) return false;
    auto alpha = [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    };
    if (!alpha(s[0])) return false;
    for (char c : s)
        if (!alpha(c) && !(c >= '0' && c <= '9')) return false;
    return true;
}

bool IsReserved(std::string_view s) {
    for (auto c : kCoordNames)
        if (s == c) return true;
    return s == "pi" || s == "e" || FindFunction(s) != nullptr;
}

}  // namespace

struct Expression::Impl {
    struct Node {
        Op op = Op::kNumber;
        Fn fn = Fn::kSin;
        int index = 0;       // kCoord, kParam; kFbm/kTurbulence: the octaves
        double value = 0.0;  // kNumber
        int col = 0;
        int first = 0;  // the first node of this node's subtree (post-order: a contiguous range)
        bool constant = true;
        std::vector<int> args;
    };
    std::string text;
    std::vector<std::string> parameters;
    std::vector<Node> nodes;  // post-order; the root is last
    bool uses_noise = false;

    double Eval(glm::dvec3 xyz, glm::dvec3 uvw, const double* params) const;
    double EvalNode(int root, glm::dvec3 xyz, glm::dvec3 uvw, const double* params) const;
};

namespace {

using Node = Expression::Impl::Node;

// ---- host semantics (the reference; the emitter must match it) ----

// Jumps (floor, ceil, fract, mod, step, the comparisons, a condition) are decided on the float
// the device holds: a double within float rounding of a jump lies on its other side there
// (cos(pi) is -1 in float, a hair above in double, and ceil makes that 1 apart).
double OnFloat(double a) { return double(float(a)); }
double Floor(double a) { return std::floor(OnFloat(a)); }
double Fract(double a) { return a - Floor(a); }
double Mod(double a, double b) { return a - b * Floor(a / b); }
double Clamp(double x, double lo, double hi) { return std::fmin(std::fmax(x, lo), hi); }
double Mix(double a, double b, double t) { return a + (b - a) * t; }
double Step(double edge, double x) { return OnFloat(x) < OnFloat(edge) ? 0.0 : 1.0; }
double Smoothstep(double e0, double e1, double x) {
    const double t = Clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// Ken Perlin's improved noise (2002), with his permutation: what kernels/common/noise.clh computes.
constexpr std::uint8_t kPerm[256] = {
    151, 160, 137, 91,  90,  15,  131, 13,  201, 95,  96,  53,  194, 233, 7,   225, 140, 36,  103,
    30,  69,  142, 8,   99,  37,  240, 21,  10,  23,  190, 6,   148, 247, 120, 234, 75,  0,   26,
    197, 62,  94,  252, 219, 203, 117, 35,  11,  32,  57,  177, 33,  88,  237, 149, 56,  87,  174,
    20,  125, 136, 171, 168, 68,  175, 74,  165, 71,  134, 139, 48,  27,  166, 77,  146, 158, 231,
    83,  111, 229, 122, 60,  211, 133, 230, 220, 105, 92,  41,  55,  46,  245, 40,  244, 102, 143,
    54,  65,  25,  63,  161, 1,   216, 80,  73,  209, 76,  132, 187, 208, 89,  18,  169, 200, 196,
    135, 130, 116, 188, 159, 86,  164, 100, 109, 198, 173, 186, 3,   64,  52,  217, 226, 250, 124,
    123, 5,   202, 38,  147, 118, 126, 255, 82,  85,  212, 207, 206, 59,  227, 47,  16,  58,  17,
    182, 189, 28,  42,  223, 183, 170, 213, 119, 248, 152, 2,   44,  154, 163, 70,  221, 153, 101,
    155, 167, 43,  172, 9,   129, 22,  39,  253, 19,  98,  108, 110, 79,  113, 224, 232, 178, 185,
    112, 104, 218, 246, 97,  228, 251, 34,  242, 193, 238, 210, 144, 12,  191, 179, 162, 241, 81,
    51,  145, 235, 249, 14,  239, 107, 49,  192, 214, 31,  181, 199, 106, 157, 184, 84,  204, 176,
    115, 121, 50,  45,  127, 4,   150, 254, 138, 236, 205, 93,  222, 114, 67,  29,  24,  72,  243,
    141, 128, 195, 78,  66,  215, 61,  156, 180};

int Perm(int i) { return kPerm[i & 255]; }

double Fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// The 12 edge gradients of the cube (and 4 repeats) by the low 4 bits of the hash.
double Grad(int hash, double x, double y, double z) {
    static constexpr std::int8_t kG[16][3] = {{1, 1, 0}, {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0},
                                              {1, 0, 1}, {-1, 0, 1}, {1, 0, -1}, {-1, 0, -1},
                                              {0, 1, 1}, {0, -1, 1}, {0, 1, -1}, {0, -1, -1},
                                              {1, 1, 0}, {0, -1, 1}, {-1, 1, 0}, {0, -1, -1}};
    const auto& g = kG[hash & 15];
    return g[0] * x + g[1] * y + g[2] * z;
}

double ImprovedNoise(double x, double y, double z) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        return std::numeric_limits<double>::quiet_NaN();
    const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    // The lattice wraps every 256 cells; fmod keeps huge coordinates exact (no int overflow).
    const int X = int(fx - 256.0 * std::floor(fx / 256.0)) & 255;
    const int Y = int(fy - 256.0 * std::floor(fy / 256.0)) & 255;
    const int Z = int(fz - 256.0 * std::floor(fz / 256.0)) & 255;
    x -= fx;
    y -= fy;
    z -= fz;
    const double u = Fade(x), v = Fade(y), w = Fade(z);
    auto corner = [&](int dx, int dy, int dz) {
        const int h = Perm(Perm(Perm(X + dx) + Y + dy) + Z + dz);
        return Grad(h, x - dx, y - dy, z - dz);
    };
    const double x00 = Mix(corner(0, 0, 0), corner(1, 0, 0), u);
    const double x10 = Mix(corner(0, 1, 0), corner(1, 1, 0), u);
    const double x01 = Mix(corner(0, 0, 1), corner(1, 0, 1), u);
    const double x11 = Mix(corner(0, 1, 1), corner(1, 1, 1), u);
    return Mix(Mix(x00, x10, v), Mix(x01, x11, v), w);
}

double Octaves(double x, double y, double z, int octaves, double lacunarity, double gain,
               bool absolute) {
    double sum = 0.0, amplitude = 1.0, frequency = 1.0;
    for (int i = 0; i < octaves; ++i) {
        const double n = ImprovedNoise(x * frequency, y * frequency, z * frequency);
        sum += amplitude * (absolute ? std::fabs(n) : n);
        amplitude *= gain;
        frequency *= lacunarity;
    }
    return sum;
}

double Bias(double b, double t) {
    if (!(b >= 0.0 && b <= 1.0) || std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
    if (t <= 0.0) return 0.0;
    if (t >= 1.0) return 1.0;
    return std::pow(t, std::log(b) / std::log(0.5));
}

double Gain(double g, double t) {
    if (!(g >= 0.0 && g <= 1.0) || std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
    return t < 0.5 ? 0.5 * Bias(1.0 - g, 2.0 * t) : 1.0 - 0.5 * Bias(1.0 - g, 2.0 - 2.0 * t);
}

double Call(const Node& n, const double* a) {
    const std::size_t count = n.args.size();
    switch (n.fn) {
        case Fn::kSin:
            return std::sin(a[0]);
        case Fn::kCos:
            return std::cos(a[0]);
        case Fn::kTan:
            return std::tan(a[0]);
        case Fn::kAsin:
            return std::asin(a[0]);
        case Fn::kAcos:
            return std::acos(a[0]);
        case Fn::kAtan:
            return std::atan(a[0]);
        case Fn::kAtan2:
            return std::atan2(a[0], a[1]);
        case Fn::kExp:
            return std::exp(a[0]);
        case Fn::kLog:
            return std::log(a[0]);
        case Fn::kPow:
            return std::pow(a[0], a[1]);
        case Fn::kSqrt:
            return std::sqrt(a[0]);
        case Fn::kAbs:
            return std::fabs(a[0]);
        case Fn::kFloor:
            return Floor(a[0]);
        case Fn::kCeil:
            return std::ceil(OnFloat(a[0]));
        case Fn::kFract:
            return Fract(a[0]);
        case Fn::kMod:
            return Mod(a[0], a[1]);
        case Fn::kMin:
            return std::fmin(a[0], a[1]);
        case Fn::kMax:
            return std::fmax(a[0], a[1]);
        case Fn::kClamp:
            return Clamp(a[0], a[1], a[2]);
        case Fn::kMix:
            return Mix(a[0], a[1], a[2]);
        case Fn::kStep:
            return Step(a[0], a[1]);
        case Fn::kSmoothstep:
            return Smoothstep(a[0], a[1], a[2]);
        case Fn::kLength:
            if (count == 1) return std::fabs(a[0]);
            if (count == 2) return std::sqrt(a[0] * a[0] + a[1] * a[1]);
            return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        case Fn::kNoise:
            return ImprovedNoise(a[0], a[1], a[2]);
        case Fn::kFbm:
        case Fn::kTurbulence:
            return Octaves(a[0], a[1], a[2], n.index,
                           count > 4 ? a[4] : AsFloat(kDefaultLacunarity),
                           count > 5 ? a[5] : AsFloat(kDefaultGain), n.fn == Fn::kTurbulence);
        case Fn::kBias:
            return Bias(a[0], a[1]);
        case Fn::kGain:
            return Gain(a[0], a[1]);
    }
    return 0.0;
}

}  // namespace

double Expression::Impl::EvalNode(int root, glm::dvec3 xyz, glm::dvec3 uvw,
                                  const double* params) const {
    // Post-order: the subtree of `root` is the contiguous range [first, root].
    std::vector<double> values(std::size_t(root) + 1, 0.0);
    std::array<double, 6> a{};
    for (int i = nodes[std::size_t(root)].first; i <= root; ++i) {
        const Node& n = nodes[std::size_t(i)];
        for (std::size_t k = 0; k < n.args.size(); ++k) a[k] = values[std::size_t(n.args[k])];
        double r = 0.0;
        switch (n.op) {
            case Op::kNumber:
                r = n.value;
                break;
            case Op::kCoord:
                r = n.index < 3 ? xyz[n.index] : uvw[n.index - 3];
                break;
            case Op::kParam:
                r = params[n.index];
                break;
            case Op::kNeg:
                r = -a[0];
                break;
            case Op::kAdd:
                r = a[0] + a[1];
                break;
            case Op::kSub:
                r = a[0] - a[1];
                break;
            case Op::kMul:
                r = a[0] * a[1];
                break;
            case Op::kDiv:
                r = a[0] / a[1];
                break;
            case Op::kPow:
                r = std::pow(a[0], a[1]);
                break;
            case Op::kLt:
                r = OnFloat(a[0]) < OnFloat(a[1]) ? 1.0 : 0.0;
                break;
            case Op::kLe:
                r = OnFloat(a[0]) <= OnFloat(a[1]) ? 1.0 : 0.0;
                break;
            case Op::kGt:
                r = OnFloat(a[0]) > OnFloat(a[1]) ? 1.0 : 0.0;
                break;
            case Op::kGe:
                r = OnFloat(a[0]) >= OnFloat(a[1]) ? 1.0 : 0.0;
                break;
            case Op::kEq:
                r = OnFloat(a[0]) == OnFloat(a[1]) ? 1.0 : 0.0;
                break;
            case Op::kNe:
                r = OnFloat(a[0]) != OnFloat(a[1]) ? 1.0 : 0.0;
                break;
            case Op::kSelect:
                r = OnFloat(a[0]) != 0.0 ? a[1] : a[2];
                break;
            case Op::kCall:
                r = Call(n, a.data());
                break;
        }
        values[std::size_t(i)] = r;
    }
    return values[std::size_t(root)];
}

double Expression::Impl::Eval(glm::dvec3 xyz, glm::dvec3 uvw, const double* params) const {
    return EvalNode(int(nodes.size()) - 1, xyz, uvw, params);
}

namespace {

// ---- lexer ----

enum class Tok : std::uint8_t {
    kEnd,
    kNumber,
    kName,
    kPlus,
    kMinus,
    kStar,
    kSlash,
    kCaret,
    kLParen,
    kRParen,
    kComma,
    kQuestion,
    kColon,
    kLt,
    kLe,
    kGt,
    kGe,
    kEq,
    kNe,
};

struct Token {
    Tok kind = Tok::kEnd;
    std::string_view text;
    int col = 0;  // 1-based
    double value = 0.0;
};

std::string Col(int col) { return "col " + std::to_string(col) + ": "; }

std::string Describe(const Token& t) {
    switch (t.kind) {
        case Tok::kEnd:
            return "the end of the expression";
        case Tok::kNumber:
            return "number '" + std::string(t.text) + "'";
        case Tok::kName:
            return "'" + std::string(t.text) + "'";
        default:
            return "'" + std::string(t.text) + "'";
    }
}

std::string CharName(char c) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x21 && u < 0x7f) return std::string("'") + c + "'";
    static const char* kHex = "0123456789abcdef";
    return std::string("byte 0x") + kHex[u >> 4] + kHex[u & 15];
}

std::vector<Token> Lex(std::string_view s) {
    std::vector<Token> out;
    std::size_t i = 0;
    auto digit = [](char c) { return c >= '0' && c <= '9'; };
    auto alpha = [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    };
    while (i < s.size()) {
        const char c = s[i];
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
            ++i;
            continue;
        }
        Token t;
        t.col = int(i) + 1;
        const std::size_t start = i;
        if (digit(c) || (c == '.' && i + 1 < s.size() && digit(s[i + 1]))) {
            while (i < s.size() && digit(s[i])) ++i;
            if (i < s.size() && s[i] == '.') {
                ++i;
                while (i < s.size() && digit(s[i])) ++i;
            }
            if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
                std::size_t j = i + 1;
                if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
                if (j >= s.size() || !digit(s[j])) {
                    throw InvalidArgument(Col(int(j) + 1) +
                                          "expected the digits of the exponent of '" +
                                          std::string(s.substr(start, j - start)) + "'");
                }
                while (j < s.size() && digit(s[j])) ++j;
                i = j;
            }
            if (i < s.size() && (alpha(s[i]) || s[i] == '.')) {
                throw InvalidArgument(Col(int(i) + 1) + "unexpected " + CharName(s[i]) +
                                      " after number '" + std::string(s.substr(start, i - start)) +
                                      "'");
            }
            t.kind = Tok::kNumber;
            t.text = s.substr(start, i - start);
            double v = 0.0;
            const auto r = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
            const bool out_of_range =
                r.ec == std::errc::result_out_of_range ||
                std::fabs(v) > double(std::numeric_limits<float>::max()) ||
                (v != 0.0 && std::fabs(v) < double(std::numeric_limits<float>::min()));
            if (out_of_range) {
                throw InvalidArgument(Col(t.col) + "number '" + std::string(t.text) +
                                      "' is out of float range (1.2e-38 to 3.4e38, or 0)");
            }
            if (r.ec != std::errc()) {
                throw InvalidArgument(Col(t.col) + "malformed number '" + std::string(t.text) +
                                      "'");
            }
            t.value = AsFloat(v);
        } else if (alpha(c)) {
            while (i < s.size() && (alpha(s[i]) || digit(s[i]))) ++i;
            t.kind = Tok::kName;
            t.text = s.substr(start, i - start);
        } else {
            const char n = i + 1 < s.size() ? s[i + 1] : '\0';
            std::size_t len = 1;
            switch (c) {
                case '+':
                    t.kind = Tok::kPlus;
                    break;
                case '-':
                    t.kind = Tok::kMinus;
                    break;
                case '*':
                    t.kind = Tok::kStar;
                    break;
                case '/':
                    t.kind = Tok::kSlash;
                    break;
                case '^':
                    t.kind = Tok::kCaret;
                    break;
                case '(':
                    t.kind = Tok::kLParen;
                    break;
                case ')':
                    t.kind = Tok::kRParen;
                    break;
                case ',':
                    t.kind = Tok::kComma;
                    break;
                case '?':
                    t.kind = Tok::kQuestion;
                    break;
                case ':':
                    t.kind = Tok::kColon;
                    break;
                case '<':
                    t.kind = n == '=' ? Tok::kLe : Tok::kLt;
                    len = n == '=' ? 2 : 1;
                    break;
                case '>':
                    t.kind = n == '=' ? Tok::kGe : Tok::kGt;
                    len = n == '=' ? 2 : 1;
                    break;
                case '=':
                    if (n != '=')
                        throw InvalidArgument(Col(t.col) +
                                              "unexpected '=' (write '==' to compare)");
                    t.kind = Tok::kEq;
                    len = 2;
                    break;
                case '!':
                    if (n != '=')
                        throw InvalidArgument(Col(t.col) +
                                              "unexpected '!' (only '!=' is an operator)");
                    t.kind = Tok::kNe;
                    len = 2;
                    break;
                default:
                    throw InvalidArgument(Col(t.col) + "unexpected character " + CharName(c));
            }
            i += len;
            t.text = s.substr(start, len);
        }
        out.push_back(t);
    }
    Token end;
    end.kind = Tok::kEnd;
    end.col = int(s.size()) + 1;
    out.push_back(end);
    return out;
}

// ---- parser: precedence climbing by one function per level ----
//   expr    := compare [ '?' expr ':' expr ]              (right-associative)
//   compare := sum [ ('<'|'<='|'>'|'>='|'=='|'!=') sum ]  (non-associative)
//   sum     := product { ('+'|'-') product }
//   product := unary { ('*'|'/') unary }
//   unary   := ('-'|'+') unary | power
//   power   := primary [ '^' unary ]                     (right-associative: -2^2 = -4, 2^-1)
//   primary := number | name | name '(' [ expr { ',' expr } ] ')' | '(' expr ')'

class Parser {
  public:
    Parser(Expression::Impl& impl, std::vector<Token> tokens)
        : impl_(impl), tokens_(std::move(tokens)) {}

    void ParseAll() {
        if (Peek().kind == Tok::kEnd) throw InvalidArgument(Col(1) + "empty expression");
        Expr();
        if (Peek().kind != Tok::kEnd) {
            const Token& t = Peek();
            if (t.kind == Tok::kRParen) throw InvalidArgument(Col(t.col) + "unmatched ')'");
            throw InvalidArgument(Col(t.col) +
                                  "expected an operator or the end of the expression, found " +
                                  Describe(t));
        }
    }

  private:
    const Token& Peek() const { return tokens_[pos_]; }
    const Token& Next() { return tokens_[pos_++]; }

    [[noreturn]] void Expected(const std::string& what) const {
        throw InvalidArgument(Col(Peek().col) + "expected " + what + ", found " + Describe(Peek()));
    }

    int Add(Op op, int col, std::vector<int> args, Fn fn = Fn::kSin) {
        if (impl_.nodes.size() >= kMaxNodes) {
            throw InvalidArgument(Col(col) + "expression too large (more than " +
                                  std::to_string(kMaxNodes) + " terms and operations)");
        }
        Node n;
        n.op = op;
        n.fn = fn;
        n.col = col;
        for (int a : args) n.constant = n.constant && impl_.nodes[std::size_t(a)].constant;
        n.first = args.empty() ? int(impl_.nodes.size()) : impl_.nodes[std::size_t(args[0])].first;
        n.args = std::move(args);
        impl_.nodes.push_back(std::move(n));
        return int(impl_.nodes.size()) - 1;
    }

    struct DepthGuard {
        Parser& p;
        DepthGuard(Parser& parser, int col) : p(parser) {
            if (++p.depth_ > kMaxDepth) {
                throw InvalidArgument(Col(col) + "expression nested too deeply (more than " +
                                      std::to_string(kMaxDepth) + " levels)");
            }
        }
        ~DepthGuard() { --p.depth_; }
    };

    int Expr() {
        DepthGuard guard(*this, Peek().col);
        const int cond = Compare();
        if (Peek().kind != Tok::kQuestion) return cond;
        const int qcol = Next().col;
        const int a = Expr();
        if (Peek().kind != Tok::kColon)
            Expected("':' to go with the '?' at col " + std::to_string(qcol));
        Next();
        const int b = Expr();
        return Add(Op::kSelect, qcol, {cond, a, b});
    }

    static bool IsComparison(Tok k) {
        return k == Tok::kLt || k == Tok::kLe || k == Tok::kGt || k == Tok::kGe || k == Tok::kEq ||
               k == Tok::kNe;
    }

    int Compare() {
        const int lhs = Sum();
        if (!IsComparison(Peek().kind)) return lhs;
        const Token op = Next();
        const int rhs = Sum();
        if (IsComparison(Peek().kind)) {
            throw InvalidArgument(Col(Peek().col) + "comparisons do not chain: put '" +
                                  std::string(op.text) + "' (col " + std::to_string(op.col) +
                                  ") or this '" + std::string(Peek().text) + "' in parentheses");
        }
        static constexpr std::pair<Tok, Op> kMap[] = {{Tok::kLt, Op::kLt}, {Tok::kLe, Op::kLe},
                                                      {Tok::kGt, Op::kGt}, {Tok::kGe, Op::kGe},
                                                      {Tok::kEq, Op::kEq}, {Tok::kNe, Op::kNe}};
        Op o = Op::kLt;
        for (auto [t, m] : kMap)
            if (t == op.kind) o = m;
        return Add(o, op.col, {lhs, rhs});
    }

    int Sum() {
        int lhs = Product();
        while (Peek().kind == Tok::kPlus || Peek().kind == Tok::kMinus) {
            const Token op = Next();
            const int rhs = Product();
            lhs = Add(op.kind == Tok::kPlus ? Op::kAdd : Op::kSub, op.col, {lhs, rhs});
        }
        return lhs;
    }

    int Product() {
        int lhs = Unary();
        while (Peek().kind == Tok::kStar || Peek().kind == Tok::kSlash) {
            const Token op = Next();
            const int rhs = Unary();
            lhs = Add(op.kind == Tok::kStar ? Op::kMul : Op::kDiv, op.col, {lhs, rhs});
        }
        return lhs;
    }

    int Unary() {
        // A loop, not recursion: a long run of signs cannot exhaust the stack.
        std::vector<int> minus_cols;
        while (Peek().kind == Tok::kMinus || Peek().kind == Tok::kPlus) {
            const Token& t = Next();
            if (t.kind == Tok::kMinus) minus_cols.push_back(t.col);
        }
        int operand = Power();
        for (auto it = minus_cols.rbegin(); it != minus_cols.rend(); ++it)
            operand = Add(Op::kNeg, *it, {operand});
        return operand;
    }

    int Power() {
        const int base = Primary();
        if (Peek().kind != Tok::kCaret) return base;
        const int col = Next().col;
        DepthGuard guard(*this, Peek().col);
        const int exponent = Unary();
        return Add(Op::kPow, col, {base, exponent});
    }

    int Primary() {
        const Token& t = Peek();
        if (t.kind == Tok::kNumber) {
            Next();
            const int n = Add(Op::kNumber, t.col, {});
            impl_.nodes.back().value = t.value;
            return n;
        }
        if (t.kind == Tok::kLParen) {
            const int col = Next().col;
            const int inner = Expr();
            if (Peek().kind != Tok::kRParen)
                Expected("')' to close the '(' at col " + std::to_string(col));
            Next();
            return inner;
        }
        if (t.kind == Tok::kName) return Name();
        Expected("a number, a name, a function call or '('");
    }

    int Name() {
        const Token t = Next();
        const std::string name(t.text);
        const bool call = Peek().kind == Tok::kLParen;
        const FunctionInfo* f = FindFunction(name);
        if (call) {
            if (!f) {
                if (IsValueName(name))
                    throw InvalidArgument(Col(t.col) + "'" + name + "' is not a function");
                throw InvalidArgument(Col(t.col) + "unknown function '" + name + "'");
            }
            return Call(*f, t);
        }
        if (f) {
            throw InvalidArgument(Col(t.col) + "'" + name + "' is a function: call it as " + name +
                                  "(...)");
        }
        for (std::size_t i = 0; i < kCoordNames.size(); ++i) {
            if (name == kCoordNames[i]) {
                const int n = Add(Op::kCoord, t.col, {});
                impl_.nodes.back().index = int(i);
                impl_.nodes.back().constant = false;
                return n;
            }
        }
        if (name == "pi" || name == "e") {
            const int n = Add(Op::kNumber, t.col, {});
            impl_.nodes.back().value = AsFloat(name == "pi" ? std::numbers::pi : std::numbers::e);
            return n;
        }
        for (std::size_t i = 0; i < impl_.parameters.size(); ++i) {
            if (name == impl_.parameters[i]) {
                const int n = Add(Op::kParam, t.col, {});
                impl_.nodes.back().index = int(i);
                impl_.nodes.back().constant = false;
                return n;
            }
        }
        std::string known = "x, y, z, u, v, w, pi, e";
        for (const auto& p : impl_.parameters) known += ", " + p;
        throw InvalidArgument(Col(t.col) + "unknown name '" + name + "' (known names: " + known +
                              ")");
    }

    bool IsValueName(const std::string& name) const {
        for (auto c : kCoordNames)
            if (name == c) return true;
        if (name == "pi" || name == "e") return true;
        for (const auto& p : impl_.parameters)
            if (name == p) return true;
        return false;
    }

    int Call(const FunctionInfo& f, const Token& name) {
        Next();  // '('
        std::vector<int> args;
        std::vector<int> cols;
        if (Peek().kind != Tok::kRParen) {
            while (true) {
                cols.push_back(Peek().col);
                args.push_back(Expr());
                if (Peek().kind == Tok::kComma) {
                    Next();
                    continue;
                }
                if (Peek().kind != Tok::kRParen)
                    Expected("',' or ')' in the arguments of '" + std::string(f.name) + "'");
                break;
            }
        }
        Next();  // ')'
        const int count = int(args.size());
        if (count < f.min_args || count > f.max_args) {
            std::string want = std::to_string(f.min_args);
            if (f.max_args != f.min_args) want += " to " + std::to_string(f.max_args);
            want += f.max_args == 1 ? " argument" : " arguments";
            throw InvalidArgument(Col(name.col) + "function '" + std::string(f.name) + "' takes " +
                                  want + ", got " + std::to_string(count));
        }
        int octaves = 0;
        if (f.fn == Fn::kFbm || f.fn == Fn::kTurbulence) {
            octaves = kDefaultOctaves;
            if (count > 3) octaves = ConstantOctaves(args[3], cols[3], f.name);
        }
        const int n = Add(Op::kCall, name.col, std::move(args), f.fn);
        impl_.nodes.back().index = octaves;
        if (IsNoise(f.fn)) impl_.uses_noise = true;
        return n;
    }

    int ConstantOctaves(int arg, int col, std::string_view fn) const {
        const std::string what = Col(col) + "the octaves of '" + std::string(fn) +
                                 "' must be a constant integer from 1 to " +
                                 std::to_string(kMaxOctaves);
        if (!impl_.nodes[std::size_t(arg)].constant)
            throw InvalidArgument(what + " (it depends on coordinates or parameters)");
        const double v = impl_.EvalNode(arg, {}, {}, nullptr);
        if (!(v >= 1.0 && v <= double(kMaxOctaves)) || v != std::floor(v)) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.9g", v);
            throw InvalidArgument(what + ", got " + buf);
        }
        return int(v);
    }

    Expression::Impl& impl_;
    std::vector<Token> tokens_;
    std::size_t pos_ = 0;
    int depth_ = 0;
};

// ---- emitter ----

std::string FloatLiteral(double value) {
    const float f = float(value);
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, f);
    std::string s(buf, r.ptr);
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s + "f";
}

// The helpers every emitted function may call, written once for both forms: $T is the value
// type (float, or at LANES above 1 common/packet.clh's vector pkf), $S the names' suffix ("" or
// "_pk"), and $SINQ the sin and cos kernel of that form (below). The text holds no comments: tests
// check every identifier in it.
constexpr const char* kHelpersTemplate = R"(#ifndef VOLART_EXPRESSION_HELPERS$S
#define VOLART_EXPRESSION_HELPERS$S
#ifndef VOLART_INLINE
#if defined(__clang__)
#define VOLART_INLINE inline __attribute__((always_inline))
#else
#define VOLART_INLINE inline
#endif
#endif
$SINQ
VOLART_INLINE $T volart_expr_sin$S($T a) { return volart_expr_sinq$S(a, 0); }
VOLART_INLINE $T volart_expr_cos$S($T a) { return volart_expr_sinq$S(a, 1); }
inline $T volart_expr_fract$S($T a) { return a - floor(a); }
inline $T volart_expr_mod$S($T a, $T b) { return a - b * floor(a / b); }
inline $T volart_expr_clamp$S($T a, $T lo, $T hi) { return fmin(fmax(a, lo), hi); }
inline $T volart_expr_mix$S($T a, $T b, $T t) { return a + (b - a) * t; }
inline $T volart_expr_step$S($T edge, $T a) { return a < edge ? ($T)0.0f : ($T)1.0f; }
inline $T volart_expr_smoothstep$S($T e0, $T e1, $T a) {
    const $T t = volart_expr_clamp$S((a - e0) / (e1 - e0), ($T)0.0f, ($T)1.0f);
    return t * t * (3.0f - 2.0f * t);
}
#endif
)";

// sin and cos without branches or calls, so that work-items run in SIMD lanes (PoCL's sin and cos
// call a range reduction it does not inline); volart_expr_sinq(a, 1) is cos(a). Both forms have
// an absolute error of about 1e-7 for |a| <= 65536 (docs/expressions.md) and give NaN for
// infinite and NaN arguments.
// One lane: Cody-Waite reduction by pi/2 in three parts, the quadrant chosen with selects, and
// Cephes' sinf/cosf minimax polynomials on [-pi/4, pi/4]. PoCL's implicit vectoriser takes it
// (a reduction by pi with the quadrant's bits, as in vectors, gets two calls' bit tests packed
// into a <2 x i32> by the SLP vectoriser, and a loop holding that is not vectorised).
constexpr const char* kSinqLane = R"(#if defined(__clang__) && __has_builtin(__builtin_rintf)
#define VOLART_EXPR_RINT(v) __builtin_rintf(v)
#else
#define VOLART_EXPR_RINT(v) rint(v)
#endif
VOLART_INLINE float volart_expr_sinq(float a, int shift) {
    const float q = VOLART_EXPR_RINT(a * 0.636619772f);
    const float r = ((a - q * 1.5703125f) - q * 4.837512969970703125e-4f) - q * 7.54978995489e-8f;
    const float z = r * r;
    const float s = r + r * z * (-1.6666654611e-1f + z * (8.3321608736e-3f - z * 1.9515295891e-4f));
    const float c = 1.0f - 0.5f * z +
                    z * z * (4.16666457e-2f + z * (-1.38873163e-3f + z * 2.44331571e-5f));
    const int n = (int)q + shift;
    const float v = (n & 1) ? c : s;
    return (n & 2) ? -v : v;
})";
// Vectors of LANES, fewer operations (the cost of an expression on CPU devices): k = rint(a / pi -
// h) by adding 1.5 * 2^23 in one fused product, which leaves k in the sum's low bits (|a| < 6.5e6),
// with h = 1/2 for cos; r = a - (k + h) pi in two fused parts, so that sin(a) = (-1)^k sin(r) and
// cos(a) = (-1)^(k+1) sin(r); sin(r) on [-pi/2, pi/2] by an odd minimax polynomial of degree 9
// (coefficients fitted for volart).
constexpr const char* kSinqLanes = R"(VOLART_INLINE pkf volart_expr_sinq_pk(pkf a, int shift) {
    const float h = shift ? 0.5f : 0.0f;
    const pkf t = fma(a, (pkf)0.318309886f, (pkf)-h) + 12582912.0f;
    const pkf k = t - 12582912.0f;
    const pkf m = shift ? k + h : k;
    const pkf r = fma(-m, (pkf)-8.74227800037248e-8f,
                          fma(-m, (pkf)3.14159274101257324f, a));
    const pkf z = r * r;
    const pkf c9 = 2.599862910e-6f, c7 = -1.980652887e-4f;
    const pkf c5 = 8.333016187e-3f, c3 = -1.666665673e-1f;
    const pkf p = fma(z, fma(z, fma(z, c9, c7), c5), c3);
    const pkf s = fma(r * z, p, r);
    return ((PK_AS_INT(t) + shift) & 1) != 0 ? -s : s;
})";

void ReplaceAll(std::string& s, const std::string& from, const std::string& to) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
}

// The helpers at one lane or in vectors (a program built with LANES above 1).
std::string Helpers(bool wide) {
    std::string s = kHelpersTemplate;
    ReplaceAll(s, "$SINQ", wide ? kSinqLanes : kSinqLane);
    ReplaceAll(s, "$T", wide ? "pkf" : "float");
    ReplaceAll(s, "$S", wide ? "_pk" : "");
    return s;
}

constexpr const char* kNoiseCheck = R"(#ifndef VOLART_NOISE_CLH
#error "this expression calls noise functions: the kernel must include common/noise.clh"
#endif
)";

// A division by a number literal is emitted as a product with its reciprocal rounded to float
// (within 1.5 ulp of the quotient, where OpenCL's `/` may be 2.5 ulp off): a division takes as
// long as a dozen products on CPU devices. The literal of the reciprocal, or none where the number
// or its reciprocal is not a normal float.
std::optional<std::string> ReciprocalOf(const Node& divisor) {
    if (divisor.op != Op::kNumber) return std::nullopt;
    const float c = float(divisor.value), rc = float(1.0 / double(c));
    if (!std::isnormal(c) || !std::isnormal(rc)) return std::nullopt;
    return FloatLiteral(rc);
}

// `name`'s definition at `lanes` 1 (`float name(float3 p, float3 uvw, params)`) or above
// (`pkf name(const TargetVoxel* t, params)`, kernels/common/control.clh, for expressions that
// RunsInLanes; the program's LANES). In lanes the nodes whose value every lane shares (numbers,
// parameters, v, w, and y and z where `yz_in_rows`: the grid's rows run along world x) are
// computed in scalar code from the row's values, which the compiler hoists out of the
// work-group's loop: once a row of work-items instead of once a lane.
std::string Emit(const Expression::Impl& impl, const std::string& name, int lanes = 1,
                 bool yz_in_rows = false, const char* params_space = "__global ") {
    const bool wide = lanes > 1;
    const std::size_t count_nodes = impl.nodes.size();
    std::vector<char> shared(count_nodes, 1);  // at 1 lane every node is a scalar
    for (std::size_t i = 0; wide && i < count_nodes; ++i) {
        const Node& n = impl.nodes[i];
        if (n.op == Op::kCoord)
            shared[i] = n.index >= 4 || (yz_in_rows && (n.index == 1 || n.index == 2));
        for (int a : n.args) shared[i] = shared[i] && shared[std::size_t(a)];
    }
    std::string out = Helpers(false) + (wide ? Helpers(true) : std::string());
    if (impl.uses_noise) out += kNoiseCheck;
    const auto type = [&](std::size_t i) { return shared[i] ? "float" : "pkf"; };
    out +=
        std::string("VOLART_INLINE ") + (wide ? "pkf " : "float ") + name +
        (wide ? "(const TargetVoxel* t, " + std::string(params_space) + "const float* params) {\n"
              : "(float3 p, float3 uvw, " + std::string(params_space) + "const float* params) {\n");
    // One SSA temporary per inner node; leaves are written in place.
    std::vector<std::string> ref(count_nodes);
    static constexpr const char* kCoord[6] = {"p.x", "p.y", "p.z", "uvw.x", "uvw.y", "uvw.z"};
    // In lanes: x y z u per lane, v and w the row's (shared), y and z the row's where shared.
    static constexpr const char* kLaneCoord[6] = {"t->p.x",   "t->p.y",   "t->p.z",
                                                  "t->uvw.x", "t->row_v", "t->row_w"};
    for (std::size_t i = 0; i < count_nodes; ++i) {
        const Node& n = impl.nodes[i];
        // A lane value from a shared one: the built-ins have no mixed scalar-vector overloads.
        const auto lane_value = [&](const std::string& v) {
            return shared[i] ? v : "(pkf)(" + v + ")";
        };
        auto arg = [&](std::size_t k) {
            const std::size_t a = std::size_t(n.args[k]);
            return shared[a] ? lane_value(ref[a]) : ref[a];
        };
        const std::string suffix = shared[i] ? "" : "_pk";
        const std::string one = lane_value("1.0f"), zero = lane_value("0.0f");
        std::string e;
        switch (n.op) {
            case Op::kNumber:
                ref[i] = FloatLiteral(n.value);
                continue;
            case Op::kCoord:
                ref[i] = !wide                       ? kCoord[n.index]
                         : shared[i] && n.index == 1 ? "t->row_y"
                         : shared[i] && n.index == 2 ? "t->row_z"
                                                     : kLaneCoord[n.index];
                continue;
            case Op::kParam:
                ref[i] = "params[" + std::to_string(n.index) + "]";
                continue;
            case Op::kNeg:
                e = "-" + arg(0);
                break;
            case Op::kAdd:
                e = arg(0) + " + " + arg(1);
                break;
            case Op::kSub:
                e = arg(0) + " - " + arg(1);
                break;
            case Op::kMul:
                e = arg(0) + " * " + arg(1);
                break;
            case Op::kDiv: {
                const auto rc = ReciprocalOf(impl.nodes[std::size_t(n.args[1])]);
                e = arg(0) + (rc ? " * " + lane_value(*rc) : " / " + arg(1));
                break;
            }
            case Op::kPow:
                e = "pow(" + arg(0) + ", " + arg(1) + ")";
                break;
            case Op::kLt:
                e = "(" + arg(0) + " < " + arg(1) + ") ? " + one + " : " + zero;
                break;
            case Op::kLe:
                e = "(" + arg(0) + " <= " + arg(1) + ") ? " + one + " : " + zero;
                break;
            case Op::kGt:
                e = "(" + arg(0) + " > " + arg(1) + ") ? " + one + " : " + zero;
                break;
            case Op::kGe:
                e = "(" + arg(0) + " >= " + arg(1) + ") ? " + one + " : " + zero;
                break;
            case Op::kEq:
                e = "(" + arg(0) + " == " + arg(1) + ") ? " + one + " : " + zero;
                break;
            case Op::kNe:
                e = "(" + arg(0) + " != " + arg(1) + ") ? " + one + " : " + zero;
                break;
            case Op::kSelect:
                e = "(" + arg(0) + " != 0.0f) ? " + arg(1) + " : " + arg(2);
                break;
            case Op::kCall: {
                const std::size_t count = n.args.size();
                auto call = [&](const char* f, std::size_t k) {
                    std::string s = std::string(f) + "(";
                    for (std::size_t j = 0; j < k; ++j) s += (j ? ", " : "") + arg(j);
                    return s + ")";
                };
                auto point = [&] {
                    const std::string xyz = arg(0) + ", " + arg(1) + ", " + arg(2);
                    return shared[i] ? "(float3)(" + xyz + ")" : xyz;
                };
                // Argument k of fbm or turbulence, or `otherwise` where it is not given; in lane
                // code its constant value (RunsInLanes).
                auto scalar_arg = [&](std::size_t k, double otherwise) {
                    if (count <= k) return FloatLiteral(otherwise);
                    if (shared[i]) return arg(k);
                    return FloatLiteral(impl.EvalNode(n.args[k], {}, {}, nullptr));
                };
                switch (n.fn) {
                    case Fn::kSin:
                        e = call(("volart_expr_sin" + suffix).c_str(), 1);
                        break;
                    case Fn::kCos:
                        e = call(("volart_expr_cos" + suffix).c_str(), 1);
                        break;
                    case Fn::kTan:
                        e = call("tan", 1);
                        break;
                    case Fn::kAsin:
                        e = call("asin", 1);
                        break;
                    case Fn::kAcos:
                        e = call("acos", 1);
                        break;
                    case Fn::kAtan:
                        e = call("atan", 1);
                        break;
                    case Fn::kAtan2:
                        e = call("atan2", 2);
                        break;
                    case Fn::kExp:
                        e = call("exp", 1);
                        break;
                    case Fn::kLog:
                        e = call("log", 1);
                        break;
                    case Fn::kPow:
                        e = call("pow", 2);
                        break;
                    case Fn::kSqrt:
                        e = call("sqrt", 1);
                        break;
                    case Fn::kAbs:
                        e = call("fabs", 1);
                        break;
                    case Fn::kFloor:
                        e = call("floor", 1);
                        break;
                    case Fn::kCeil:
                        e = call("ceil", 1);
                        break;
                    case Fn::kFract:
                        e = call(("volart_expr_fract" + suffix).c_str(), 1);
                        break;
                    case Fn::kMod:
                        e = call(("volart_expr_mod" + suffix).c_str(), 2);
                        break;
                    case Fn::kMin:
                        e = call("fmin", 2);
                        break;
                    case Fn::kMax:
                        e = call("fmax", 2);
                        break;
                    case Fn::kClamp:
                        e = call(("volart_expr_clamp" + suffix).c_str(), 3);
                        break;
                    case Fn::kMix:
                        e = call(("volart_expr_mix" + suffix).c_str(), 3);
                        break;
                    case Fn::kStep:
                        e = call(("volart_expr_step" + suffix).c_str(), 2);
                        break;
                    case Fn::kSmoothstep:
                        e = call(("volart_expr_smoothstep" + suffix).c_str(), 3);
                        break;
                    case Fn::kLength:
                        if (count == 1)
                            e = call("fabs", 1);
                        else if (count == 2)
                            e = "sqrt(" + arg(0) + " * " + arg(0) + " + " + arg(1) + " * " +
                                arg(1) + ")";
                        else
                            e = "sqrt(" + arg(0) + " * " + arg(0) + " + " + arg(1) + " * " +
                                arg(1) + " + " + arg(2) + " * " + arg(2) + ")";
                        break;
                    case Fn::kNoise:
                        e = "improved_noise" + suffix + "(" + point() + ")";
                        break;
                    case Fn::kFbm:
                    case Fn::kTurbulence:
                        // In lanes the lacunarity and gain are constants (RunsInLanes).
                        e = std::string(n.fn == Fn::kFbm ? "fbm_noise" : "turbulence_noise") +
                            suffix + "(" + point() + ", " + std::to_string(n.index) + ", " +
                            scalar_arg(4, kDefaultLacunarity) + ", " + scalar_arg(5, kDefaultGain) +
                            ")";
                        break;
                    case Fn::kBias:
                        e = call("perlin_bias", 2);
                        break;
                    case Fn::kGain:
                        e = call("perlin_gain", 2);
                        break;
                }
                break;
            }
        }
        ref[i] = std::to_string(i);
        ref[i].insert(0, 1, 't');
        out += "    const " + std::string(type(i)) + " " + ref[i] + " = " + e + ";\n";
    }
    const bool splat = wide && shared.back();
    out += "    return " + (splat ? "(pkf)(" + ref.back() + ")" : ref.back()) + ";\n}\n";
    return out;
}

void CheckFunctionName(const std::string& name) {
    if (!IsIdentifier(name) || name.rfind("volart_expr_", 0) == 0) {
        throw InvalidArgument("expression: function name '" + name +
                              "' is not a plain identifier (letters, digits, '_'; at most 64)");
    }
}

}  // namespace

Expression Expression::Parse(const std::string& text, const std::vector<std::string>& parameters) {
    auto impl = std::make_shared<Impl>();
    impl->text = text;
    std::set<std::string> seen;
    for (const auto& p : parameters) {
        if (!IsIdentifier(p))
            throw InvalidArgument("expression parameter '" + p +
                                  "' is not a name (letters, digits and '_', at most 64)");
        if (IsReserved(p))
            throw InvalidArgument("expression parameter '" + p + "' is a reserved name");
        if (!seen.insert(p).second)
            throw InvalidArgument("expression parameter '" + p + "' is given twice");
    }
    impl->parameters = parameters;
    Parser parser(*impl, Lex(text));
    parser.ParseAll();
    return Expression(std::move(impl));
}

std::vector<Expression> Expression::ParseList(const std::vector<std::string>& texts,
                                              const std::vector<std::string>& parameters) {
    std::vector<Expression> out;
    out.reserve(texts.size());
    for (std::size_t i = 0; i < texts.size(); ++i) {
        try {
            out.push_back(Parse(texts[i], parameters));
        } catch (const InvalidArgument& e) {
            throw InvalidArgument("component " + std::to_string(i + 1) + ": " + e.what());
        }
    }
    return out;
}

double Expression::Evaluate(glm::dvec3 xyz, glm::dvec3 uvw,
                            const std::vector<double>& params) const {
    if (params.size() != impl_->parameters.size()) {
        throw InvalidArgument("expression '" + impl_->text + "' takes " +
                              std::to_string(impl_->parameters.size()) + " parameters, got " +
                              std::to_string(params.size()));
    }
    return impl_->Eval(xyz, uvw, params.data());
}

std::string Expression::ToOpenCL(const std::string& function_name) const {
    CheckFunctionName(function_name);
    return Emit(*impl_, function_name);
}

const std::string& Expression::text() const { return impl_->text; }
const std::vector<std::string>& Expression::parameters() const { return impl_->parameters; }
bool Expression::IsConstant() const { return impl_->nodes.back().constant; }
bool Expression::UsesNoise() const { return impl_->uses_noise; }

std::string ToOpenCL(const std::vector<Expression>& components, const std::string& function_name) {
    CheckFunctionName(function_name);
    if (components.empty() || components.size() > 4) {
        throw InvalidArgument("expression list: " + std::to_string(components.size()) +
                              " components, want 1 to 4");
    }
    if (components.size() == 1) return components[0].ToOpenCL(function_name);
    std::string out;
    const std::string type = "float" + std::to_string(components.size());
    std::string body = "    return (" + type + ")(";
    for (std::size_t i = 0; i < components.size(); ++i) {
        if (components[i].parameters() != components[0].parameters()) {
            throw InvalidArgument("expression list: component " + std::to_string(i + 1) +
                                  " has other parameters than component 1");
        }
        const std::string name = function_name + "_c" + std::to_string(i);
        out += Emit(*components[i].impl_, name);
        body += (i ? ", " : "") + name + "(p, uvw, params)";
    }
    out += "VOLART_INLINE " + type + " " + function_name +
           "(float3 p, float3 uvw, __global const float* params) {\n" + body + ");\n}\n";
    return out;
}

namespace detail {

bool RunsInLanes(const Expression& e) {
    const auto& nodes = e.impl_->nodes;
    for (const auto& n : nodes) {
        if (n.op != Op::kCall) continue;
        if (n.fn == Fn::kBias || n.fn == Fn::kGain) return false;  // scalar in noise.clh
        if (n.fn == Fn::kFbm || n.fn == Fn::kTurbulence) {
            for (std::size_t k = 4; k < n.args.size(); ++k)
                if (!nodes[std::size_t(n.args[k])].constant) return false;
        }
    }
    return true;
}

bool HasColumnParts(const Expression& e) {
    const auto& nodes = e.impl_->nodes;
    std::vector<char> in_rows(nodes.size()), calls(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const Node& n = nodes[i];
        in_rows[i] = n.op == Op::kCoord && n.index != 0 && n.index != 3;  // not x or u
        calls[i] = n.op == Op::kCall && !n.constant;  // a constant call is folded
        for (int a : n.args) {
            in_rows[i] = in_rows[i] || in_rows[std::size_t(a)];
            calls[i] = calls[i] || calls[std::size_t(a)];
        }
        if (calls[i] && !in_rows[i] && !n.constant) return true;
    }
    return false;
}

std::string RenderExpressionCode(const Expression& e, const std::string& function_name) {
    CheckFunctionName(function_name);
    return Emit(*e.impl_, function_name, 1, false, "");
}

std::string ExpressionComponentsCode(const std::vector<Expression>& components,
                                     const std::string& name, int lanes, bool yz_in_rows) {
    std::string out;
    for (std::size_t i = 0; i < components.size(); ++i) {
        if (lanes > 1 && !RunsInLanes(components[i]))
            throw InvalidArgument("expression '" + components[i].text() + "' has no lane form");
        out += Emit(*components[i].impl_, name + "_c" + std::to_string(i), lanes, yz_in_rows);
    }
    return out;
}

}  // namespace detail
}  // namespace volart
