// volart animate: renders a range of an animation's frames into a folder, skipping those already
// written whole (each frame's files are written atomically, so one that exists is whole), with
// progress on the terminal, and encodes the whole sequence with ffmpeg on request.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "host/cli/commands.hpp"
#include "volart/animation.hpp"
#include "volart/error.hpp"

extern char** environ;

namespace volart::cli {

namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_interrupted = 0;

// The first Ctrl-C lets the frame being rendered finish, so it is written whole; a second one
// stops at once (the default action).
void OnInterrupt(int signal) {
    g_interrupted = 1;
    std::signal(signal, SIG_DFL);
}

std::optional<fs::path> FindOnPath(const std::string& program) {
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "";
    for (std::size_t begin = 0; begin <= dirs.size();) {
        std::size_t end = dirs.find(':', begin);
        if (end == std::string::npos) end = dirs.size();
        const fs::path candidate = fs::path(dirs.substr(begin, end - begin)) / program;
        if (end > begin && access(candidate.c_str(), X_OK) == 0) return candidate;
        begin = end + 1;
    }
    return std::nullopt;
}

std::string Seconds(double s) {
    char buf[32];
    if (s < 60)
        std::snprintf(buf, sizeof buf, "%.2f s", s);
    else
        std::snprintf(buf, sizeof buf, "%d:%02d", int(s) / 60, int(s) % 60);
    return buf;
}

// Reports each frame: a bar redrawn in place on a terminal, one line a frame otherwise.
class Progress {
  public:
    Progress(bool quiet, std::size_t total) : quiet_(quiet), tty_(isatty(2)), total_(total) {}

    void Frame(int frame, double seconds, bool skipped) {
        ++done_;
        if (!skipped) times_.push_back(seconds);
        if (quiet_) return;
        const double left = Estimate() * double(total_ - done_);
        if (tty_) {
            const int width = 30, filled = int(double(width) * double(done_) / double(total_));
            std::fprintf(stderr, "\r\033[Kframe %d, %zu of %zu [%s%s] %s a frame, %s left", frame,
                         done_, total_, std::string(std::size_t(filled), '#').c_str(),
                         std::string(std::size_t(width - filled), '-').c_str(),
                         Seconds(times_.empty() ? 0.0 : times_.back()).c_str(),
                         Seconds(left).c_str());
            if (done_ == total_) std::fprintf(stderr, "\n");
        } else if (skipped) {
            std::printf("frame %d (%zu of %zu): written before, skipped\n", frame, done_, total_);
        } else {
            std::printf("frame %d (%zu of %zu): %s, about %s left\n", frame, done_, total_,
                        Seconds(seconds).c_str(), Seconds(left).c_str());
        }
        std::fflush(stdout);
    }
    void Break() const {
        if (tty_ && !quiet_ && done_ != total_) std::fprintf(stderr, "\n");
    }

    // Seconds a frame: the mean after the first (which builds the kernels and the objects).
    double Estimate() const {
        if (times_.size() < 2) return times_.empty() ? 0.0 : times_[0];
        double sum = 0.0;
        for (std::size_t i = 1; i < times_.size(); ++i) sum += times_[i];
        return sum / double(times_.size() - 1);
    }
    const std::vector<double>& times() const { return times_; }

  private:
    bool quiet_, tty_;
    std::size_t total_, done_ = 0;
    std::vector<double> times_;
};

// Runs ffmpeg over every frame's PNG into `video` (written under a temporary name and renamed, so
// a failed encode leaves nothing).
void EncodeVideo(const fs::path& ffmpeg, const fs::path& dir, const std::string& name, int digits,
                 double fps, const fs::path& video, bool quiet) {
    std::string pattern;
    for (char c : (dir / name).string()) {
        if (c == '%') pattern += '%';  // a '%' of the folder's or the scene's name, not a field
        pattern += c;
    }
    pattern += "_%0" + std::to_string(digits) + "d.png";
    const std::string ext = video.extension().string();
    const fs::path temp = video.parent_path() / ("." + video.stem().string() + ".partial" + ext);
    std::vector<std::string> args = {
        ffmpeg.string(),     "-nostdin",      "-y", "-loglevel", "error", "-framerate",
        std::to_string(fps), "-start_number", "0",  "-i",        pattern};
    if (ext == ".gif") {
        // One palette for the whole sequence, made from its frames: a GIF has 256 colours.
        args.insert(args.end(), {"-filter_complex", "split[a][b];[a]palettegen[p];[b][p]paletteuse",
                                 "-loop", "0"});
    } else if (ext == ".webm") {
        args.insert(args.end(), {"-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "30"});
    } else {
        // H.264 wants even sizes and 4:2:0 for players to show it.
        args.insert(args.end(), {"-c:v", "libx264", "-crf", "18", "-pix_fmt", "yuv420p", "-vf",
                                 "pad=ceil(iw/2)*2:ceil(ih/2)*2"});
    }
    args.push_back(temp.string());
    std::error_code ec;
    if (!video.parent_path().empty()) fs::create_directories(video.parent_path(), ec);
    if (ec)
        throw IoError(video.parent_path().string() +
                      ": cannot create the video's folder: " + ec.message());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (int e = posix_spawn(&pid, ffmpeg.c_str(), nullptr, nullptr, argv.data(), environ))
        throw IoError(ffmpeg.string() + ": cannot run it: " + std::strerror(e));
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fs::remove(temp, ec);
        throw IoError("--video " + video.string() + ": ffmpeg failed (" +
                      (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                         : std::string("killed by a signal")) +
                      "); its messages are above");
    }
    fs::rename(temp, video, ec);
    if (ec) {
        fs::remove(temp, ec);
        throw IoError(video.string() + ": cannot write the video: " + ec.message());
    }
    if (!quiet) std::cout << "wrote " << video.string() << "\n";
}

}  // namespace

int Animate(const AnimateOptions& o) {
    const std::string &out_dir = o.out_dir, &frames_text = o.frames, &video_text = o.video;
    const bool quiet = o.quiet;
    const Animation animation = Animation::Load(o.scene);
    const FrameRange range = frames_text.empty()
                                 ? FrameRange{0, animation.frame_count() - 1, 1}
                                 : FrameRange::Parse(frames_text, animation.frame_count());
    const OutputSpec& output = animation.output();
    const std::string& name = output.name;
    std::optional<fs::path> ffmpeg;
    if (!video_text.empty()) {
        const std::string ext = fs::path(video_text).extension().string();
        if (ext != ".mp4" && ext != ".mov" && ext != ".mkv" && ext != ".webm" && ext != ".gif")
            throw UsageError("--video " + video_text +
                             ": the name must end in .mp4, .mov, .mkv, .webm or .gif");
        if (!output.png)
            throw InvalidArgument(
                "--video encodes the frames' PNGs, and the scene's output has "
                "\"png\": false");
        ffmpeg = FindOnPath("ffmpeg");
        if (!ffmpeg)
            throw InvalidArgument(
                "--video needs ffmpeg, which is not on the PATH (Debian: apt-get install ffmpeg); "
                "without --video the frames are written as PNG and EXR");
    }
    // Frame k's output, and its files.
    const auto frame_output = [&](int k) {
        OutputSpec o = output;
        o.name = animation.FrameName(k);
        return o;
    };
    const auto frame_files = [&](int k) {
        const OutputSpec o = frame_output(k);
        std::vector<fs::path> files;
        if (o.png) files.push_back(fs::path(out_dir) / (o.name + ".png"));
        if (o.exr) files.push_back(fs::path(out_dir) / (o.name + ".exr"));
        return files;
    };
    const auto written = [&](int k) {
        const auto files = frame_files(k);
        return std::all_of(files.begin(), files.end(), [](const fs::path& p) {
            std::error_code ec;
            return fs::is_regular_file(p, ec);
        });
    };

    Context context(o.device);
    if (!quiet)
        std::cout << "device: " << context.device().name << " (" << context.device().platform
                  << ")\n";
    AnimationRenderer renderer(context, animation);
    const std::vector<int> frames = range.Frames();
    Progress progress(quiet, frames.size());
    std::signal(SIGINT, OnInterrupt);
    std::signal(SIGTERM, OnInterrupt);
    int rendered = 0, skipped = 0, last_done = -1;
    double first_seconds = 0.0;
    for (int k : frames) {
        if (g_interrupted) break;
        if (!o.overwrite && written(k)) {
            ++skipped;
            progress.Frame(k, 0.0, true);
            continue;
        }
        const auto start = std::chrono::steady_clock::now();
        const ImageBuffers images = renderer.Render(k);
        WriteOutputs(frame_output(k), images, out_dir);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (rendered++ == 0) first_seconds = seconds;
        last_done = k;
        progress.Frame(k, seconds, false);
    }
    progress.Break();
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    const std::string folder = fs::path(out_dir).string();
    if (g_interrupted) {
        std::cerr << "volart: interrupted "
                  << (rendered ? "after frame " + std::to_string(last_done)
                               : std::string("before any frame was rendered"))
                  << ": " << rendered
                  << " frames rendered; run the same command again to go on from there\n";
        return 130;
    }
    if (!quiet) {
        std::vector<double> times = progress.times();
        std::printf(
            "%d frames rendered, %d written before and skipped, into %s (%s_%0*d ... "
            "%s_%0*d)\n",
            rendered, skipped, folder.c_str(), name.c_str(), animation.frame_digits(), range.first,
            name.c_str(), animation.frame_digits(), frames.back());
        if (times.size() > 1) {
            std::sort(times.begin() + 1, times.end());
            std::printf("time a frame: median %s (the first, with kernel and object builds: %s)\n",
                        Seconds(times[1 + (times.size() - 1) / 2]).c_str(),
                        Seconds(first_seconds).c_str());
        } else if (rendered == 1) {
            std::printf("time a frame: %s (with kernel and object builds)\n",
                        Seconds(first_seconds).c_str());
        }
    }
    if (ffmpeg) {
        std::vector<int> missing;
        for (int k = 0; k < animation.frame_count(); ++k)
            if (!written(k)) missing.push_back(k);
        if (!missing.empty())
            throw InvalidArgument("--video: " + std::to_string(missing.size()) + " of the " +
                                  std::to_string(animation.frame_count()) + " frames are not in " +
                                  folder + " yet (the first is frame " +
                                  std::to_string(missing.front()) +
                                  "); render them, then run again with --video");
        EncodeVideo(*ffmpeg, out_dir, name, animation.frame_digits(), animation.fps(), video_text,
                    quiet);
    }
    return 0;
}

}  // namespace volart::cli
