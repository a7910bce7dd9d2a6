// Shared helpers of the benchmark executables: flags (--iters, --warmup, --device, ...), timing
// (median and minimum of wall times with the device finished inside the timed region) and the one
// parsable line per configuration that every benchmark prints.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "volart/context.hpp"

namespace volart::bench {

class Flags {
  public:
    Flags(int argc, char** argv) {
        for (int i = 1; i < argc; ++i) {
            std::string key = argv[i];
            if (key.rfind("--", 0) != 0) throw std::invalid_argument("unexpected argument " + key);
            if (i + 1 >= argc) throw std::invalid_argument(key + " needs a value");
            values_[key.substr(2)] = argv[++i];
        }
    }
    std::string Get(const std::string& key, const std::string& fallback) {
        used_.push_back(key);
        auto it = values_.find(key);
        return it == values_.end() ? fallback : it->second;
    }
    int Int(const std::string& key, int fallback) {
        const int v = std::stoi(Get(key, std::to_string(fallback)));
        if (v < 0) throw std::invalid_argument("--" + key + " must not be negative");
        return v;
    }
    // Fails on flags nobody asked for (typos).
    void CheckAllUsed() const {
        for (const auto& [k, v] : values_)
            if (std::find(used_.begin(), used_.end(), k) == used_.end())
                throw std::invalid_argument("unknown flag --" + k);
    }

  private:
    std::map<std::string, std::string> values_;
    std::vector<std::string> used_;
};

struct Timing {
    double median_ms = 0;  // wall time
    double min_ms = 0;
    // CPU time of the whole process (a CPU device's worker threads included), median: on a
    // shared machine it varies much less with other load than wall time does.
    double cpu_median_ms = 0;
};

inline double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

inline double ProcessCpuMs() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Runs each of `works` `warmup` times untimed, then `iters` rounds that run each once, in turn;
// each must finish the device. Ratios of the medians then compare the same stretches of time,
// which matters on a machine whose other jobs come and go. `before`, if given, runs untimed
// before every run (e.g. to restore data that a work changes in place).
inline std::vector<Timing> MeasureInterleaved(int warmup, int iters,
                                              const std::vector<std::function<void()>>& works,
                                              const std::function<void()>& before = {}) {
    for (const auto& work : works) {
        for (int i = 0; i < warmup; ++i) {
            if (before) before();
            work();
        }
    }
    std::vector<std::vector<double>> wall(works.size()), cpu(works.size());
    for (int i = 0; i < std::max(iters, 1); ++i) {
        for (std::size_t w = 0; w < works.size(); ++w) {
            if (before) before();
            const double c0 = ProcessCpuMs();
            const auto t0 = std::chrono::steady_clock::now();
            works[w]();
            wall[w].push_back(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count());
            cpu[w].push_back(ProcessCpuMs() - c0);
        }
    }
    std::vector<Timing> out;
    for (std::size_t w = 0; w < works.size(); ++w)
        out.push_back(
            {Median(wall[w]), *std::min_element(wall[w].begin(), wall[w].end()), Median(cpu[w])});
    return out;
}

// Runs `work` `warmup` times untimed, then `iters` times timed; `work` must finish the device.
inline Timing Measure(int warmup, int iters, const std::function<void()>& work) {
    return MeasureInterleaved(warmup, iters, {work})[0];
}

// "model name" of /proc/cpuinfo and the hardware threads.
inline std::string Machine() {
    std::ifstream in("/proc/cpuinfo");
    std::string line, model = "unknown cpu";
    while (std::getline(in, line)) {
        if (line.rfind("model name", 0) == 0) {
            model = line.substr(line.find(':') + 2);
            break;
        }
    }
    return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads";
}

inline void PrintHeader(const Context& ctx) {
    std::printf("# machine: %s\n# device: %s (%s, %s)\n# lanes: filters %d, rays %d\n",
                Machine().c_str(), ctx.device().name.c_str(), ctx.device().platform.c_str(),
                ctx.device().version.c_str(), ctx.filter_lanes(), ctx.ray_lanes());
}

}  // namespace volart::bench
