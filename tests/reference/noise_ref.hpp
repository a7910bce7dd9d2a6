// Plain double-precision references for the noise family of kernels/common/noise.clh: a direct port
// of Ken Perlin's reference ImprovedNoise.java (SIGGRAPH 2002,
// https://mrl.cs.nyu.edu/~perlin/noise/), written as he wrote it (a doubled 512-entry table, the h
// & 15 branches of grad), so it shares nothing with the kernel's packed tables and branch-free
// selects. Then fBm, turbulence and Perlin & Hoffert's bias and gain (SIGGRAPH 1989) as their
// defining sums and formulas.
#pragma once

#include <cmath>
#include <limits>

namespace volart::ref {

class ImprovedNoise {
  public:
    static double Noise(double x, double y, double z) {
        static const Table p;
        const int X = JavaInt(std::floor(x)) & 255, Y = JavaInt(std::floor(y)) & 255,
                  Z = JavaInt(std::floor(z)) & 255;
        x -= std::floor(x);
        y -= std::floor(y);
        z -= std::floor(z);
        const double u = Fade(x), v = Fade(y), w = Fade(z);
        const int A = p[X] + Y, AA = p[A] + Z, AB = p[A + 1] + Z;
        const int B = p[X + 1] + Y, BA = p[B] + Z, BB = p[B + 1] + Z;
        return Lerp(
            w,
            Lerp(v, Lerp(u, Grad(p[AA], x, y, z), Grad(p[BA], x - 1, y, z)),
                 Lerp(u, Grad(p[AB], x, y - 1, z), Grad(p[BB], x - 1, y - 1, z))),
            Lerp(v, Lerp(u, Grad(p[AA + 1], x, y, z - 1), Grad(p[BA + 1], x - 1, y, z - 1)),
                 Lerp(u, Grad(p[AB + 1], x, y - 1, z - 1), Grad(p[BB + 1], x - 1, y - 1, z - 1))));
    }

    // Perlin's permutation, the one the kernel must reproduce.
    static constexpr int kPermutation[256] = {
        151, 160, 137, 91,  90,  15,  131, 13,  201, 95,  96,  53,  194, 233, 7,   225, 140, 36,
        103, 30,  69,  142, 8,   99,  37,  240, 21,  10,  23,  190, 6,   148, 247, 120, 234, 75,
        0,   26,  197, 62,  94,  252, 219, 203, 117, 35,  11,  32,  57,  177, 33,  88,  237, 149,
        56,  87,  174, 20,  125, 136, 171, 168, 68,  175, 74,  165, 71,  134, 139, 48,  27,  166,
        77,  146, 158, 231, 83,  111, 229, 122, 60,  211, 133, 230, 220, 105, 92,  41,  55,  46,
        245, 40,  244, 102, 143, 54,  65,  25,  63,  161, 1,   216, 80,  73,  209, 76,  132, 187,
        208, 89,  18,  169, 200, 196, 135, 130, 116, 188, 159, 86,  164, 100, 109, 198, 173, 186,
        3,   64,  52,  217, 226, 250, 124, 123, 5,   202, 38,  147, 118, 126, 255, 82,  85,  212,
        207, 206, 59,  227, 47,  16,  58,  17,  182, 189, 28,  42,  223, 183, 170, 213, 119, 248,
        152, 2,   44,  154, 163, 70,  221, 153, 101, 155, 167, 43,  172, 9,   129, 22,  39,  253,
        19,  98,  108, 110, 79,  113, 224, 232, 178, 185, 112, 104, 218, 246, 97,  228, 251, 34,
        242, 193, 238, 210, 144, 12,  191, 179, 162, 241, 81,  51,  145, 235, 249, 14,  239, 107,
        49,  192, 214, 31,  181, 199, 106, 157, 184, 84,  204, 176, 115, 121, 50,  45,  127, 4,
        150, 254, 138, 236, 205, 93,  222, 114, 67,  29,  24,  72,  243, 141, 128, 195, 78,  66,
        215, 61,  156, 180};

    static double Grad(int hash, double x, double y, double z) {
        const int h = hash & 15;
        const double u = h < 8 ? x : y, v = h < 4 ? y : h == 12 || h == 14 ? x : z;
        return ((h & 1) == 0 ? u : -u) + ((h & 2) == 0 ? v : -v);
    }

  private:
    // Java's (int) of a double: NaN gives 0, out-of-range values saturate.
    static int JavaInt(double v) {
        if (std::isnan(v)) return 0;
        if (v >= 2147483647.0) return std::numeric_limits<int>::max();
        if (v <= -2147483648.0) return std::numeric_limits<int>::min();
        return int(v);
    }
    struct Table {
        int p[512];
        Table() {
            for (int i = 0; i < 256; ++i) p[256 + i] = p[i] = kPermutation[i];
        }
        int operator[](int i) const { return p[i]; }
    };
    static double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
    static double Lerp(double t, double a, double b) { return a + t * (b - a); }
};

inline double Noise(double x, double y, double z) { return ImprovedNoise::Noise(x, y, z); }

// sum over i < octaves of gain^i * noise(p * lacunarity^i), at the octave points noise.clh
// documents: scales l_0 = 1, l_{i+1} = l_i * lacunarity and the points p * l_i rounded to float,
// and the amplitudes likewise in float (so that the sums, not the rounding of the points, are
// compared). The noise and the sum are in double.
inline double Fbm(float x, float y, float z, int octaves, float lacunarity, float gain) {
    double sum = 0;
    float amplitude = 1, scale = 1;
    for (int i = 0; i < octaves; ++i) {
        const float px = x * scale, py = y * scale, pz = z * scale;
        sum += double(amplitude) * Noise(px, py, pz);
        amplitude *= gain;
        scale *= lacunarity;
    }
    return sum;
}

// The same sum of |noise(p * l_i)|.
inline double Turbulence(float x, float y, float z, int octaves, float lacunarity, float gain) {
    double sum = 0;
    float amplitude = 1, scale = 1;
    for (int i = 0; i < octaves; ++i) {
        const float px = x * scale, py = y * scale, pz = z * scale;
        sum += double(amplitude) * std::abs(Noise(px, py, pz));
        amplitude *= gain;
        scale *= lacunarity;
    }
    return sum;
}

// t^(ln b / ln 0.5) with the documented edges of noise.clh: NaN for b outside [0, 1] (or NaN),
// t clamped to [0, 1], 0 at t = 0 and 1 at t = 1 for every b (the limits for b = 0 and b = 1).
inline double Bias(double b, double t) {
    if (!(b >= 0 && b <= 1) || std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
    if (t <= 0) return 0;
    if (t >= 1) return 1;
    return std::pow(t, std::log(b) / std::log(0.5));
}

// Perlin & Hoffert: bias(1 - g, 2t) / 2 below t = 0.5, 1 - bias(1 - g, 2 - 2t) / 2 above.
inline double Gain(double g, double t) {
    if (!(g >= 0 && g <= 1) || std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
    return t < 0.5 ? Bias(1 - g, 2 * t) / 2 : 1 - Bias(1 - g, 2 - 2 * t) / 2;
}

}  // namespace volart::ref
