// Animations: the "animation" key of a scene file (docs/animation.md) parsed into tracks, each
// frame's scene made by writing the tracks' values for that frame into the scene's JSON and
// parsing it, and the frames rendered with the objects kept while the modelling part stays.
#include "volart/animation.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "host/scene/json_node.hpp"
#include "host/scene/scene_json.hpp"
#include "volart/error.hpp"

namespace volart {

namespace {

using detail::json;
using detail::Node;

enum class Interpolation { kSmooth, kLinear, kStep };

// Keyed values of one or more components over frames: keys strictly increasing, held before the
// first and after the last.
struct Track {
    std::vector<double> frames;
    std::vector<std::vector<double>> values;  // [key][component]
    Interpolation interpolation = Interpolation::kSmooth;
    bool monotone = true;  // smooth: never overshoot the keys (PCHIP) rather than Catmull-Rom

    std::vector<double> At(double frame) const {
        if (frame <= frames.front()) return values.front();
        if (frame >= frames.back()) return values.back();
        const std::size_t i =
            std::size_t(std::upper_bound(frames.begin(), frames.end(), frame) - frames.begin()) - 1;
        const double h = frames[i + 1] - frames[i], s = (frame - frames[i]) / h;
        if (interpolation == Interpolation::kStep) return values[i];
        std::vector<double> v(values[i].size());
        for (std::size_t c = 0; c < v.size(); ++c) {
            const double a = values[i][c], b = values[i + 1][c];
            if (interpolation == Interpolation::kLinear) {
                v[c] = a + (b - a) * s;
                continue;
            }
            // Cubic Hermite: h00 a + h10 h ma + h01 b + h11 h mb.
            const double ma = Tangent(i, c), mb = Tangent(i + 1, c);
            const double s2 = s * s, s3 = s2 * s;
            v[c] = (2 * s3 - 3 * s2 + 1) * a + (s3 - 2 * s2 + s) * h * ma + (3 * s2 - 2 * s3) * b +
                   (s3 - s2) * h * mb;
        }
        return v;
    }

  private:
    double Slope(std::size_t i, std::size_t c) const {  // of segment i
        return (values[i + 1][c] - values[i][c]) / (frames[i + 1] - frames[i]);
    }
    // The tangent at key i: one-sided at the ends; inside, the weighted harmonic mean of the
    // neighbouring slopes, 0 where they differ in sign (PCHIP, Fritsch and Carlson: monotone
    // between keys), or the central difference (Catmull-Rom).
    double Tangent(std::size_t i, std::size_t c) const {
        if (i == 0) return Slope(0, c);
        if (i + 1 == frames.size()) return Slope(i - 1, c);
        const double d0 = Slope(i - 1, c), d1 = Slope(i, c);
        const double h0 = frames[i] - frames[i - 1], h1 = frames[i + 1] - frames[i];
        if (!monotone) return (values[i + 1][c] - values[i - 1][c]) / (h0 + h1);
        if (d0 * d1 <= 0) return 0;
        const double w0 = 2 * h1 + h0, w1 = h1 + 2 * h0;
        return (w0 + w1) / (w0 / d0 + w1 / d1);
    }
};

// A keyed number of the scene, at a JSON pointer.
struct Parameter {
    json::json_pointer pointer;
    bool integer = false;  // the scene has an integer there: frames get the nearest integer
    Track track;
};

// Parses the "keys" of a track into `track`, in frame order; `read` gives a key's values from its
// node (to track.values) and returns its frame.
template <class Read>
void ParseKeys(const Node& list, int frame_count, Track& track, Read read) {
    const auto keys = list.Array();
    if (keys.empty()) list.Fail("needs at least one key");
    for (const Node& key : keys) {
        const int frame = read(key, track);
        if (frame > frame_count - 1)
            key.Fail("frame " + std::to_string(frame) + " is past the last frame (" +
                     std::to_string(frame_count - 1) + ")");
        if (!track.frames.empty() && frame <= track.frames.back())
            key.Fail("frame " + std::to_string(frame) +
                     " does not come after the previous key's frame (" +
                     std::to_string(int(track.frames.back())) + ")");
        track.frames.push_back(frame);
    }
}

Interpolation ParseInterpolation(const Node& n) {
    return n.Choice<Interpolation>({{"smooth", Interpolation::kSmooth},
                                    {"linear", Interpolation::kLinear},
                                    {"step", Interpolation::kStep}});
}

std::string FrameOrigin(const std::string& origin, int k) {
    return origin + " (frame " + std::to_string(k) + ")";
}

}  // namespace

FrameRange FrameRange::Parse(const std::string& text, int frame_count) {
    const auto fail = [&](const std::string& why) -> FrameRange {
        throw InvalidArgument("--frames '" + text + "': " + why);
    };
    // A whole non-negative number at text[pos...], advancing pos; -1 when there is none.
    const auto number = [&](std::size_t& pos) {
        std::size_t end = pos;
        while (end < text.size() && text[end] >= '0' && text[end] <= '9') ++end;
        if (end == pos || end - pos > 9) return -1;
        const int v = std::stoi(text.substr(pos, end - pos));
        pos = end;
        return v;
    };
    FrameRange r;
    std::size_t pos = 0;
    r.first = number(pos);
    if (r.first < 0) return fail("expected A, A-B, A-B:S or A-:S with whole frame numbers");
    r.last = r.first;
    if (pos < text.size() && text[pos] == '-') {
        ++pos;
        r.last = pos < text.size() && text[pos] != ':' ? number(pos) : frame_count - 1;
        if (r.last < 0) return fail("expected a frame number after '-'");
        if (pos < text.size() && text[pos] == ':') {
            ++pos;
            r.stride = number(pos);
            if (r.stride < 1) return fail("the stride after ':' must be a whole number >= 1");
        }
    }
    if (pos != text.size()) return fail("unexpected '" + text.substr(pos) + "'");
    const std::string frames = "the sequence has frames 0-" + std::to_string(frame_count - 1);
    if (r.last < r.first) return fail("the last frame comes before the first");
    if (r.first > frame_count - 1) return fail(frames);
    if (r.last > frame_count - 1) return fail(frames);
    return r;
}

std::vector<int> FrameRange::Frames() const {
    std::vector<int> out;
    for (int k = first; k <= last; k += stride) out.push_back(k);
    return out;
}

struct Animation::Impl {
    json doc;  // the scene, without its "animation" key
    std::filesystem::path base_dir;
    std::string origin;
    OutputSpec output;
    int frame_count = 1;
    double fps = 24.0;
    int digits = 4;
    // Turntable: the turn of frame k, and whether the lights turn with the camera.
    bool turntable = false;
    double degrees = 0.0;
    bool lights_turn = true;
    // Camera keys: eye, target, up and, if every key gives it, fov.
    std::optional<Track> camera;
    bool camera_fov = false;
    std::vector<Parameter> parameters;
    // Names the modelling part reads besides volumes and objects (ModellingPart).
    std::set<std::string> model_controls, model_tables;

    // The turns a framing camera fits the object at: every frame's, or for a long sequence
    // kMaxFitTurns spread evenly over the turn (the distance changes slowly with the angle; for
    // one turn they lie a quarter of a degree apart).
    static constexpr int kMaxFitTurns = 1440;
    std::vector<float> turns;

    float Turn(int k) const {
        const bool whole_turns = std::fmod(std::abs(degrees), 360.0) == 0.0;
        const int steps = whole_turns ? frame_count : frame_count - 1;
        return steps > 0 ? float(degrees * k / steps) : 0.0f;
    }

    json FrameDoc(int k) const {
        json d = doc;
        for (const Parameter& p : parameters) {
            const double v = p.track.At(k)[0];
            if (p.integer)
                d[p.pointer] = std::llround(v);
            else
                d[p.pointer] = v;
        }
        if (camera) {
            const std::vector<double> v = camera->At(k);
            json& c = d["camera"];
            for (const char* framing : {"azimuth", "elevation", "fill"}) c.erase(framing);
            c["eye"] = {v[0], v[1], v[2]};
            c["target"] = {v[3], v[4], v[5]};
            c["up"] = {v[6], v[7], v[8]};
            if (camera_fov) c["fov"] = v[9];
        }
        return d;
    }

    Scene FrameScene(int k) const {
        Scene scene = detail::ParseScene(FrameDoc(k), base_dir, FrameOrigin(origin, k));
        if (turntable) {
            scene.camera.turn = Turn(k);
            scene.camera.lights_turn = lights_turn;
            scene.camera.turns = turns;
        }
        scene.output.name = FrameName(k);
        return scene;
    }

    std::string FrameName(int k) const {
        std::string number = std::to_string(k);
        number.insert(0, std::size_t(std::max(0, digits - int(number.size()))), '0');
        return output.name + "_" + number;
    }

    json ModellingPart(const json& d) const {
        json part = {{"volumes", d.at("volumes")}, {"objects", d.at("objects")}};
        for (const auto& name : model_controls) part["controls"][name] = d.at("controls").at(name);
        for (const auto& name : model_tables)
            part["transfer_functions"][name] = d.at("transfer_functions").at(name);
        return part;
    }
};

Animation::Animation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Animation::Animation(Animation&&) noexcept = default;
Animation& Animation::operator=(Animation&&) noexcept = default;
Animation::~Animation() = default;

Animation Animation::Parse(const std::string& json_text, const std::filesystem::path& base_dir,
                           const std::string& origin) {
    auto impl = std::make_unique<Impl>();
    impl->doc = detail::ParseJson(json_text, origin);
    impl->base_dir = base_dir;
    impl->origin = origin;
    const Scene base = detail::ParseScene(impl->doc, base_dir, origin);
    impl->output = base.output;
    const Node root(impl->doc, "", origin);
    const Node a = root.At("animation");
    a.Object({"frames", "fps", "turntable", "camera_keys", "parameters"});
    impl->frame_count = a.At("frames").Int(1, 1000000);
    impl->digits = std::max(4, int(std::to_string(impl->frame_count - 1).size()));
    if (auto f = a.Get("fps")) impl->fps = f->Float(0.01, 1000);
    if (a.Has("turntable") && a.Has("camera_keys"))
        a.Fail("give a turntable or camera keys, not both");
    if (auto t = a.Get("turntable")) {
        t->Object({"degrees", "lights"});
        impl->turntable = true;
        impl->degrees = t->Has("degrees") ? t->At("degrees").Float(-36000, 36000) : 360.0;
        if (auto l = t->Get("lights"))
            impl->lights_turn = l->Choice<bool>({{"turn", true}, {"fixed", false}});
        const int n = std::min(impl->frame_count, Impl::kMaxFitTurns);
        for (int j = 0; j < n; ++j)
            impl->turns.push_back(n == impl->frame_count
                                      ? impl->Turn(j)
                                      : float(impl->degrees * j / std::max(n - 1, 1)));
    }
    if (auto keys = a.Get("camera_keys")) {
        Track track;
        track.monotone = false;  // a camera path is smooth through its keys (Catmull-Rom)
        const glm::vec3 scene_up = base.camera.framing ? glm::vec3(0, 0, 1) : base.camera.camera.up;
        int with_fov = 0;
        ParseKeys(*keys, impl->frame_count, track, [&](const Node& key, Track& t) {
            key.Object({"frame", "eye", "target", "up", "fov"});
            const glm::vec3 eye = key.At("eye").Vec<3>(), target = key.At("target").Vec<3>();
            const glm::vec3 up = key.Has("up") ? key.At("up").Vec<3>() : scene_up;
            std::vector<double> v = {eye.x,    eye.y, eye.z, target.x, target.y,
                                     target.z, up.x,  up.y,  up.z};
            if (auto fov = key.Get("fov")) {
                v.push_back(fov->Float(0.01, 179.9));
                ++with_fov;
            }
            t.values.push_back(std::move(v));
            return key.At("frame").Int(0, 1000000);
        });
        if (with_fov != 0 && with_fov != int(track.values.size()))
            keys->Fail("give 'fov' in every key or in none");
        impl->camera_fov = with_fov != 0;
        impl->camera = std::move(track);
    }
    if (auto params = a.Get("parameters")) {
        for (const Node& p : params->Array()) {
            p.Object({"pointer", "keys", "interpolation"});
            Parameter param;
            const std::string text = p.At("pointer").String();
            try {
                param.pointer = json::json_pointer(text);
            } catch (const json::exception&) {
                p.At("pointer").Fail("'" + text + "' is not a JSON pointer (/key/index/...)");
            }
            if (text.rfind("/animation", 0) == 0)
                p.At("pointer").Fail("an animation does not animate its own keys");
            if (!impl->doc.contains(param.pointer) || !impl->doc[param.pointer].is_number())
                p.At("pointer").Fail("'" + text + "' names no number of the scene");
            param.integer = impl->doc[param.pointer].is_number_integer();
            if (auto i = p.Get("interpolation")) param.track.interpolation = ParseInterpolation(*i);
            ParseKeys(p.At("keys"), impl->frame_count, param.track, [](const Node& key, Track& t) {
                const auto pair = key.Array();
                if (pair.size() != 2) key.Fail("expected [frame, value]");
                t.values.push_back({pair[1].Number()});
                return pair[0].Int(0, 1000000);
            });
            impl->parameters.push_back(std::move(param));
        }
    }
    impl->doc.erase("animation");
    for (const auto& [name, obj] : base.objects) {
        for (const FilterSpec& f : obj.filters) {
            if (!f.control.empty()) impl->model_controls.insert(f.control);
            if (f.kind == FilterSpec::Kind::kLookup) impl->model_tables.insert(f.transfer_function);
        }
    }
    // Every frame's scene is checked now, so that a long run does not stop halfway.
    for (int k = 0; k < impl->frame_count; ++k) impl->FrameScene(k);
    return Animation(std::move(impl));
}

Animation Animation::Load(const std::filesystem::path& path) {
    return Parse(detail::ReadTextFile(path, "scene file"), path.parent_path(),
                 path.filename().string());
}

int Animation::frame_count() const { return impl_->frame_count; }
double Animation::fps() const { return impl_->fps; }
int Animation::frame_digits() const { return impl_->digits; }
const OutputSpec& Animation::output() const { return impl_->output; }
std::string Animation::FrameName(int k) const { return impl_->FrameName(k); }

Scene Animation::Frame(int k) const {
    if (k < 0 || k >= impl_->frame_count)
        throw InvalidArgument("frame " + std::to_string(k) + " is outside the sequence (0-" +
                              std::to_string(impl_->frame_count - 1) + ")");
    return impl_->FrameScene(k);
}

bool Animation::ModellingDiffers(int k, int j) const {
    return impl_->ModellingPart(impl_->FrameDoc(k)) != impl_->ModellingPart(impl_->FrameDoc(j));
}

AnimationRenderer::AnimationRenderer(Context& context, const Animation& animation)
    : context_(context), animation_(animation) {}
AnimationRenderer::~AnimationRenderer() = default;

ImageBuffers AnimationRenderer::Render(int frame) {
    const Scene scene = animation_.Frame(frame);
    modelled_ = !renderer_ || animation_.ModellingDiffers(renderer_frame_, frame);
    if (modelled_) {
        renderer_ = std::make_unique<SceneRenderer>(context_, scene);
        renderer_frame_ = frame;
    }
    return renderer_->Render(scene);
}

}  // namespace volart
