// The modelling filters of scene files: one entry of Kinds() per filter kind, with its keys,
// parser, control arity and run beside each other, so that adding a kind is one entry (and its
// FilterSpec::Kind value).
#include "host/scene/model_parse.hpp"

#include <algorithm>
#include <vector>

#include "volart/distance.hpp"
#include "volart/filters.hpp"
#include "volart/model.hpp"
#include "volart/stroke.hpp"

namespace volart::detail {

ControlVolume::Boundary ParseBoundary(const Node& b) {
    return b.Choice<ControlVolume::Boundary>(
        {{"clamp", ControlVolume::Boundary::kClamp}, {"zero", ControlVolume::Boundary::kZero}});
}

// 1 to 4 strings: a string alone or an array of them.
std::vector<Node> OneToFour(const Node& n, const char* what) {
    if (n.value().is_string()) return {n};
    const auto list = n.Array();
    if (list.empty() || list.size() > 4) n.Fail(std::string("expected 1 to 4 ") + what);
    return list;
}

namespace {

// A stroke filter's settings (stroke.hpp); the library checks the values again, with its own
// messages, when it runs.
StrokeSettings ParseStroke(const Node& n) {
    using S = StrokeSettings;
    S s;
    if (auto v = n.Get("shape"))
        s.shape = v->Choice<S::Shape>({{"sphere", S::Shape::kSphere},
                                       {"ellipsoid", S::Shape::kEllipsoid},
                                       {"capsule", S::Shape::kCapsule}});
    if (auto v = n.Get("radius")) s.radius = v->Float(1e-6, 1e6);
    if (auto v = n.Get("length")) s.length = v->Float(1e-6, 1e6);
    if (auto v = n.Get("orientation"))
        s.orientation = v->Choice<S::Orientation>({{"gradient", S::Orientation::kGradient},
                                                   {"direction", S::Orientation::kDirection},
                                                   {"random", S::Orientation::kRandom}});
    if (auto v = n.Get("direction")) {
        s.direction = v->Vec<3>();
        if (glm::length(s.direction) == 0.0f) v->Fail("must be non-zero");
    }
    if (auto v = n.Get("spacing")) s.spacing = v->Float(1e-6, 1e6);
    if (auto v = n.Get("jitter")) s.jitter = v->Float(0, 1);
    if (auto v = n.Get("density")) s.density = v->Float(0, 1e6);
    if (auto list = n.Get("attractors")) {
        const auto items = list->Array();
        if (items.size() > std::size_t(S::kMaxAttractors))
            list->Fail("at most " + std::to_string(S::kMaxAttractors) + " attractors");
        for (const Node& a : items) {
            a.Object({"position", "strength", "radius"});
            Attractor at;
            at.position = a.At("position").Vec<3>();
            if (auto v = a.Get("strength")) at.strength = v->Float();
            if (auto v = a.Get("radius")) at.radius = v->Float(1e-6, 1e9);
            s.attractors.push_back(at);
        }
    }
    if (auto v = n.Get("min_value")) s.min_value = v->Float();
    if (auto v = n.Get("max_value")) s.max_value = v->Float();
    if (s.min_value > s.max_value) n.Fail("min_value is above max_value");
    if (auto v = n.Get("value")) s.value = v->Float();
    if (auto v = n.Get("value_from_source")) s.value_from_source = v->Bool();
    if (auto v = n.Get("softness")) s.softness = v->Float(0, 1);
    if (auto v = n.Get("blend"))
        s.blend = v->Choice<S::Blend>(
            {{"max", S::Blend::kMax}, {"add", S::Blend::kAdd}, {"replace", S::Blend::kReplace}});
    if (auto v = n.Get("seed")) s.seed = std::uint32_t(v->Int(0, 4294967295L));
    return s;
}

struct Kind {
    FilterSpec::Kind kind;
    const char* name;
    std::vector<std::string> keys;  // besides "type"
    const char* control_key;        // the key naming its control volume
    std::function<void(const Node&, FilterSpec&)> parse;
    std::function<int(const FilterSpec&)> arity;
    // How it runs: point-wise kinds as a step of a filter chain, the others on their own.
    std::function<void(FilterChain&, const FilterSpec&, const FilterRuntime&)> chain;
    std::function<void(Volume&, const FilterSpec&, const FilterRuntime&)> apply;
};

const std::vector<Kind>& Kinds() {
    using K = FilterSpec::Kind;
    static const std::vector<Kind> kKinds = {
        {K::kLookup,
         "lookup",
         {"transfer_function", "source", "control", "into"},
         "control",
         [](const Node& n, FilterSpec& f) {
             f.transfer_function = n.At("transfer_function").String();
             if (n.Has("source") && n.Has("control"))
                 n.Fail("give either 'source' (a channel) or 'control', not both");
             if (auto c = n.Get("control")) f.control = c->String();
             if (auto into = n.Get("into")) {
                 for (const auto& [channel, component] : into->Items()) {
                     f.into.push_back({channel, component.Choice<LookupComponent>(
                                                    {{"red", LookupComponent::kRed},
                                                     {"green", LookupComponent::kGreen},
                                                     {"blue", LookupComponent::kBlue},
                                                     {"opacity", LookupComponent::kOpacity}})});
                 }
                 if (f.into.empty() || f.into.size() > 4) into->Fail("expected 1 to 4 channels");
             }
         },
         [](const FilterSpec& f) { return f.control.empty() ? 0 : 1; },
         [](FilterChain& chain, const FilterSpec& f, const FilterRuntime& rt) {
             const DeviceTransferFunction& table = rt.table(f.transfer_function);
             if (f.control.empty() && f.into.empty()) {
                 chain.Classify(table, f.source);
                 return;
             }
             using C = LookupComponent;
             const std::vector<LookupTarget> all = {
                 {"opacity", C::kOpacity}, {"red", C::kRed}, {"green", C::kGreen}, {"blue", C::kBlue}};
             chain.Lookup(
                 f.control.empty() ? ChainControl::Own({f.source}) : rt.chain_control(f.control),
                 table, f.into.empty() ? all : f.into);
         },
         nullptr},
        {K::kDistance,
         "distance",
         {"iso", "mode", "signed", "source", "output"},
         "control",
         [](const Node& n, FilterSpec& f) {
             f.distance.iso = n.At("iso").Float();
             if (auto m = n.Get("mode"))
                 f.distance.mode = m->Choice<DistanceMode>(
                     {{"surface", DistanceMode::kSurface}, {"voxel", DistanceMode::kVoxel}});
             f.distance.signed_distance = true;  // hypertextures need the inside
             if (auto v = n.Get("signed")) f.distance.signed_distance = v->Bool();
             f.output = "distance";
         },
         [](const FilterSpec&) { return 0; },
         nullptr,
         [](Volume& volume, const FilterSpec& f, const FilterRuntime&) {
             DistanceVolume(volume, f.distance, f.source, f.output);
         }},
        {K::kSmooth,
         "smooth",
         {"channel", "sigma", "output"},
         "control",
         [](const Node& n, FilterSpec& f) { f.sigma = n.At("sigma").Float(1e-6, 1e6); },
         [](const FilterSpec&) { return 0; },
         nullptr,
         [](Volume& volume, const FilterSpec& f, const FilterRuntime&) {
             Smooth(volume, f.channel, f.sigma, f.output);
         }},
        {K::kScale,
         "scale",
         {"channel", "control"},
         "control",
         [](const Node& n, FilterSpec& f) { f.control = n.At("control").String(); },
         [](const FilterSpec&) { return 1; },
         [](FilterChain& chain, const FilterSpec& f, const FilterRuntime& rt) {
             chain.Scale(f.channel, rt.chain_control(f.control));
         },
         nullptr},
        {K::kDistort,
         "distort",
         {"channel", "control", "boundary", "output"},
         "control",
         [](const Node& n, FilterSpec& f) {
             f.control = n.At("control").String();
             if (auto b = n.Get("boundary")) f.boundary = ParseBoundary(*b);
         },
         [](const FilterSpec&) { return 3; },
         nullptr,
         [](Volume& volume, const FilterSpec& f, const FilterRuntime& rt) {
             Distort(volume, f.channel, rt.control(f.control), f.boundary, f.output);
         }},
        {K::kMaterialise,
         "materialise",
         {"control", "channels"},
         "control",
         [](const Node& n, FilterSpec& f) {
             f.control = n.At("control").String();
             for (const Node& ch : OneToFour(n.At("channels"), "channel names"))
                 f.channels.push_back(ch.String());
         },
         [](const FilterSpec& f) { return int(f.channels.size()); },
         [](FilterChain& chain, const FilterSpec& f, const FilterRuntime& rt) {
             chain.Materialise(rt.chain_control(f.control), f.channels);
         },
         nullptr},
        {K::kStroke,
         "stroke",
         {"channel", "output", "shape", "radius", "length", "orientation", "direction", "spacing",
          "jitter", "density", "density_control", "attractors", "min_value", "max_value", "value",
          "value_from_source", "softness", "blend", "seed"},
         "density_control",
         [](const Node& n, FilterSpec& f) {
             f.stroke = ParseStroke(n);
             if (auto c = n.Get("density_control")) f.control = c->String();
         },
         [](const FilterSpec& f) { return f.control.empty() ? 0 : 1; },
         nullptr,
         [](Volume& volume, const FilterSpec& f, const FilterRuntime& rt) {
             StrokeSettings settings = f.stroke;
             if (!f.control.empty()) settings.density_control = rt.control(f.control);
             Stroke(volume, f.channel, settings, f.output);
         }},
    };
    return kKinds;
}

const Kind& KindOf(const FilterSpec& f) {
    for (const Kind& k : Kinds())
        if (k.kind == f.kind) return k;
    throw Error("modelling filter kind " + std::to_string(int(f.kind)) + " has no table entry");
}

}  // namespace

FilterSpec ParseModelFilter(const Node& n) {
    const Kind* kind = &TypedEntry(n, Kinds(), "value");
    FilterSpec f;
    f.kind = kind->kind;
    kind->parse(n, f);
    if (auto s = n.Get("source")) f.source = s->String();
    if (auto c = n.Get("channel")) f.channel = c->String();
    if (auto v = n.Get("output")) {
        f.output = v->String();
        if (f.output.empty()) v->Fail("expected a channel name");
    }
    return f;
}

int WantedArity(const FilterSpec& f) { return KindOf(f).arity(f); }

const char* ControlKey(const FilterSpec& f) { return KindOf(f).control_key; }

bool NamesChannel(const FilterSpec& f, const std::string& channel) {
    std::vector<std::string> n = {f.source, f.channel, f.output};
    n.insert(n.end(), f.channels.begin(), f.channels.end());
    for (const auto& t : f.into) n.push_back(t.channel);
    return std::find(n.begin(), n.end(), channel) != n.end();
}

void ApplyModelFilters(
    Volume& volume, const std::vector<FilterSpec>& filters,
    const std::vector<std::string>& temporary,
    const std::function<std::vector<std::string>(const std::string&)>& own_channels,
    const FilterRuntime& runtime, const CvgTree* cvg) {
    // The object's channels filter f names (FilterSpec's channel fields mean the same in every
    // kind; unused ones keep their defaults, which at worst keeps a temporary stored).
    const auto names = [&](const FilterSpec& f, const std::string& channel) {
        const std::vector<std::string> own = own_channels(f.control);
        return NamesChannel(f, channel) || std::find(own.begin(), own.end(), channel) != own.end();
    };
    FilterChain chain(volume);
    if (cvg) chain.Cvg(*cvg);
    // The pending steps, followed by filters [next, end): a temporary they write that no later
    // filter names need not be stored.
    const auto run = [&](std::size_t next) {
        const std::vector<std::string> written = chain.Writes();
        for (const auto& t : temporary) {
            bool later = false;
            for (std::size_t i = next; i < filters.size(); ++i)
                later = later || names(filters[i], t);
            if (!later && !volume.HasChannel(t) &&
                std::find(written.begin(), written.end(), t) != written.end())
                chain.Temporary(t);
        }
        chain.Run();
    };
    for (std::size_t i = 0; i < filters.size(); ++i) {
        const Kind& kind = KindOf(filters[i]);
        if (kind.chain) {
            kind.chain(chain, filters[i], runtime);
            continue;
        }
        run(i);
        kind.apply(volume, filters[i], runtime);
    }
    run(filters.size());
    for (const auto& t : temporary)
        if (volume.HasChannel(t)) volume.RemoveChannel(t);
}

}  // namespace volart::detail
