#pragma once
// Animation: the scene file's "animation" section (docs/scene.md) and the frame numbers of
// `pelt render --frames`. A camera path is either a turntable (the scene's camera turned about an
// axis through its target, `degrees` over `frames` frames) or keyframes (eye, target and field of
// view at given frames, interpolated linearly or smoothly). Frames are numbered from 1, as
// Blender numbers them; frame 1 of a turntable is the still camera. A light with
// "follow_camera" keeps its place relative to the camera: it is given in the world as it stands
// for the still camera and turns and moves with the camera from frame to frame.
//
// Everything here is a pure function of the description and the frame number, so frame N is the
// same picture whichever other frames a process renders (a render farm splits a shot freely).

#include <pelt/core/math.h>
#include <pelt/core/names.h>
#include <pelt/geometry/mesh.h>
#include <pelt/raster/camera.h>
#include <pelt/render/lights.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pelt {

class JsonReader;

enum class CameraPath { Still, Turntable, Keyframes };
enum class Interpolation { Linear, Smooth };
inline constexpr auto kInterpolationNames =
    name_table<Interpolation>({{Interpolation::Linear, "linear"}, {Interpolation::Smooth, "smooth"}});

struct TurntableDesc {
  int frames = 36;           // frames per `degrees` (frame frames+1 is frame 1 again at 360)
  float degrees = 360.0f;    // counter-clockwise seen from the axis' tip
  std::optional<Vec3> axis;  // unit; default: the camera's up
};

struct CameraKey {
  int frame = 1;
  Vec3 eye{0};
  std::optional<Vec3> target;    // default: the still camera's target
  std::optional<float> fov_deg;  // default: the camera section's fov_deg
};

struct AnimationDesc {
  CameraPath path = CameraPath::Still;
  TurntableDesc turntable;
  std::vector<CameraKey> keys;  // strictly increasing frames
  // Smooth: a cubic through every key (tangents from the neighbouring keys, zero at the first and
  // last key, so the camera eases in and out); linear: straight between keys.
  Interpolation interpolation = Interpolation::Smooth;
  bool animated() const { return path != CameraPath::Still; }
};

// Reads the "animation" object; throws InputError naming the key.
void read_animation(JsonReader r, AnimationDesc& d);

// The camera at `frame`: the still camera (make_camera(base, ...)) moved along the path. Frames
// before the first key hold the first key, frames after the last hold the last.
Camera animated_camera(const AnimationDesc& anim, const CameraDesc& base, const Bounds& bounds, int width,
                       int height, float margin, int frame);

// The lights for a frame seen through `cam`: every light with follow_camera carried by the rigid
// motion from `still` to `cam` (its direction turned, its position moved); the others as given.
std::vector<LightDesc> lights_for_camera(const std::vector<LightDesc>& lights, const Camera& still,
                                         const Camera& cam);
bool any_light_follows_camera(const std::vector<LightDesc>& lights);

// ---- Frame ranges and output names (`pelt render --frames`).

struct FrameRange {
  int first = 1, last = 1, step = 1;
  std::vector<int> frames() const;
};
// "N", "START-END" or "START-ENDxSTEP" (0 <= START <= END, STEP >= 1). Throws UsageError.
FrameRange parse_frame_range(const std::string& text);

// The number of '#' in the last run of them in the file name of `pattern` (0 when none).
int frame_placeholder_width(const std::filesystem::path& pattern);
// `pattern` with its last run of '#' in the file name replaced by `frame`, zero-padded to the
// run's length (Blender's convention: out_####.png, frame 7 -> out_0007.png). Unchanged when
// the name has no '#'.
std::filesystem::path frame_path(const std::filesystem::path& pattern, int frame);

}  // namespace pelt
