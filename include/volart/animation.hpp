// Animations (docs/animation.md): a scene file's "animation" key makes a sequence of frames from
// the scene, as a turntable or camera keyframes, with keyframed scene parameters (any number in
// the scene, named by a JSON pointer). Frame k's scene is the file's scene with that frame's
// values; `volart animate` renders a range of frames of it.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "volart/context.hpp"
#include "volart/scene.hpp"

namespace volart {

// Frames first, first + stride, ... up to last, of a sequence; as written on the command line,
// "A", "A-B", "A-B:S" or "A-:S" (to the last frame).
struct FrameRange {
    int first = 0;
    int last = 0;
    int stride = 1;

    // Parses `text` for a sequence of `frame_count` frames; InvalidArgument names what is wrong
    // (not a range, out of the sequence, a stride below 1).
    static FrameRange Parse(const std::string& text, int frame_count);
    std::vector<int> Frames() const;
};

class Animation {
  public:
    // Parses a scene with an "animation" key. Errors are InvalidArgument naming `origin` and the
    // key path, as ParseScene's: keys out of the sequence or out of order, a pointer that names
    // no number of the scene, a turntable and camera keys at once, and what ParseScene refuses
    // in the scene or in any frame's scene.
    static Animation Parse(const std::string& json_text, const std::filesystem::path& base_dir,
                           const std::string& origin);
    static Animation Load(const std::filesystem::path& path);  // also IoError if unreadable

    Animation(Animation&&) noexcept;
    Animation& operator=(Animation&&) noexcept;
    ~Animation();

    int frame_count() const;
    double fps() const;
    // The scene of frame k (0 <= k < frame_count()), its output named FrameName(k).
    Scene Frame(int k) const;
    // The scene's output (as the file gives it: the frames' files are <name>_<k>.png, .exr).
    const OutputSpec& output() const;
    // <name>_<k>, k zero-padded to frame_digits() (at least 4, so that names sort).
    std::string FrameName(int k) const;
    int frame_digits() const;
    // Whether frames k and j differ in their modelling part (volumes, controls, objects and the
    // transfer functions of the objects' filters), so that j cannot reuse k's objects.
    bool ModellingDiffers(int k, int j) const;

  private:
    struct Impl;
    explicit Animation(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// Renders an animation's frames on one context: kernels are built once for the sequence, and
// the objects once for all the frames that share a modelling part. The context and the animation
// must outlive it.
class AnimationRenderer {
  public:
    AnimationRenderer(Context& context, const Animation& animation);
    ~AnimationRenderer();
    ImageBuffers Render(int frame);
    // Whether the last Render built the objects (the first does; later ones when keyframed
    // parameters change the modelling part).
    bool modelled() const { return modelled_; }

  private:
    Context& context_;
    const Animation& animation_;
    std::unique_ptr<SceneRenderer> renderer_;
    int renderer_frame_ = -1;  // the frame whose modelling part renderer_ holds
    bool modelled_ = false;
};

}  // namespace volart
