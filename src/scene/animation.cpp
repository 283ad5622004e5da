#include <pelt/scene/animation.h>

#include <pelt/core/error.h>
#include <pelt/io/json_reader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace fs = std::filesystem;

namespace pelt {
namespace {

constexpr int kMaxFrame = 9999999;

void read_turntable(JsonReader r, TurntableDesc& d) {
  d.frames = int(r.integer("frames", d.frames, 1, kMaxFrame));
  d.degrees = float(r.number("degrees", d.degrees, -36000.0, 36000.0));
  if (r.is_string("axis")) {
    if (r.string("axis", "up") != "up") r.fail("axis", "\"up\" or a direction [x, y, z]");
  } else if (auto a = r.direction("axis")) {
    d.axis = *a;
  }
  r.finish();
}

CameraKey read_key(JsonReader& r) {
  CameraKey k;
  if (!r.has("frame")) r.fail("frame", "a frame number");
  if (!r.has("eye")) r.fail("eye", "an eye position [x, y, z]");
  k.frame = int(r.integer("frame", 1, 0, kMaxFrame));
  k.eye = *r.vec3("eye");
  k.target = r.vec3("target");
  if (r.has("fov_deg")) k.fov_deg = float(r.number("fov_deg", 30.0, 1.0, 170.0));
  if (k.target && glm::length(k.eye - *k.target) < 1e-9f)
    r.fail("eye", "an eye position away from the target");
  r.finish();
  return k;
}

void read_camera_path(JsonReader r, AnimationDesc& d) {
  const bool turntable = r.has("turntable"), keyframes = r.has("keyframes");
  if (turntable && keyframes) r.fail("keyframes", "a turntable or keyframes, not both");
  if (turntable) {
    d.path = CameraPath::Turntable;
    read_turntable(r.object("turntable"), d.turntable);
  } else if (keyframes) {
    d.path = CameraPath::Keyframes;
    auto keys = r.object_array("keyframes");
    if (keys.empty()) r.fail("keyframes", "at least one keyframe");
    for (JsonReader& k : keys) {
      d.keys.push_back(read_key(k));
      if (d.keys.size() > 1 && d.keys.back().frame <= d.keys[d.keys.size() - 2].frame)
        k.fail("frame",
               "a frame after the previous keyframe's " + std::to_string(d.keys[d.keys.size() - 2].frame));
    }
  }
  d.interpolation = r.enumeration("interpolation", d.interpolation, kInterpolationNames);
  if (r.has("interpolation") && !keyframes)
    r.fail("interpolation", "keyframes beside it (a turntable has none)");
  r.finish();
}

// Hermite weights at t in [0, 1]: p0, m0, p1, m1.
struct Hermite {
  float h00, h10, h01, h11;
  explicit Hermite(float t) {
    const float t2 = t * t, t3 = t2 * t;
    h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  }
};

// A keyed value at `frame`: `get(key)` reads it. Smooth: tangents (p[i+1] - p[i-1]) / (f[i+1] -
// f[i-1]) in value per frame, zero at the ends.
template <class T, class Get>
T interpolate(const std::vector<CameraKey>& keys, Interpolation mode, int frame, Get get) {
  if (frame <= keys.front().frame) return get(keys.front());
  if (frame >= keys.back().frame) return get(keys.back());
  size_t i = 0;
  while (keys[i + 1].frame <= frame) ++i;
  const float f0 = float(keys[i].frame), f1 = float(keys[i + 1].frame), span = f1 - f0;
  const float t = (float(frame) - f0) / span;
  const T p0 = get(keys[i]), p1 = get(keys[i + 1]);
  if (mode == Interpolation::Linear) return p0 + (p1 - p0) * t;
  auto tangent = [&](size_t k) {
    if (k == 0 || k + 1 == keys.size()) return T(0);
    return (get(keys[k + 1]) - get(keys[k - 1])) / float(keys[k + 1].frame - keys[k - 1].frame);
  };
  const Hermite h(t);
  return p0 * h.h00 + tangent(i) * (span * h.h10) + p1 * h.h01 + tangent(i + 1) * (span * h.h11);
}

Mat3 camera_basis(const Camera& c) {
  return Mat3(c.right, c.up, -c.forward);
}

}  // namespace

void read_animation(JsonReader r, AnimationDesc& d) {
  read_camera_path(r.object("camera"), d);
  r.finish();
}

Camera animated_camera(const AnimationDesc& anim, const CameraDesc& base, const Bounds& bounds, int width,
                       int height, float margin, int frame) {
  const Camera still = make_camera(base, bounds, width, height, margin);
  if (anim.path == CameraPath::Still) return still;
  CameraDesc d = base;
  d.target = still.target;
  if (anim.path == CameraPath::Turntable) {
    const TurntableDesc& t = anim.turntable;
    // In double: frame numbers up to 10^7 keep their angle exact to well below a pixel.
    const double turns = double(frame - 1) / double(t.frames);
    const float angle = float(std::fmod(double(t.degrees) * turns, 360.0) * (M_PI / 180.0));
    const Vec3 axis = t.axis.value_or(base.up);
    const Mat4 rot = glm::rotate(Mat4(1.0f), angle, axis);
    d.eye = still.target + Vec3(rot * Vec4(still.eye - still.target, 0.0f));
    return make_camera(d, bounds, width, height, margin);
  }
  const auto& keys = anim.keys;
  const Interpolation m = anim.interpolation;
  d.eye = interpolate<Vec3>(keys, m, frame, [](const CameraKey& k) { return k.eye; });
  d.target =
      interpolate<Vec3>(keys, m, frame, [&](const CameraKey& k) { return k.target.value_or(still.target); });
  d.fov_deg = interpolate<float>(keys, m, frame,
                                 [&](const CameraKey& k) { return k.fov_deg.value_or(base.fov_deg); });
  if (glm::length(*d.eye - *d.target) < 1e-9f) d.eye = *d.target + still.eye - still.target;
  return make_camera(d, bounds, width, height, margin);
}

bool any_light_follows_camera(const std::vector<LightDesc>& lights) {
  return std::any_of(lights.begin(), lights.end(), [](const LightDesc& l) { return l.follow_camera; });
}

std::vector<LightDesc> lights_for_camera(const std::vector<LightDesc>& lights, const Camera& still,
                                         const Camera& cam) {
  // The rotation that takes the still camera's axes onto this camera's (both orthonormal).
  const Mat3 rot = camera_basis(cam) * glm::transpose(camera_basis(still));
  std::vector<LightDesc> out = lights;
  for (LightDesc& l : out) {
    if (!l.follow_camera) continue;
    l.direction = glm::normalize(rot * l.direction);
    l.position = cam.eye + rot * (l.position - still.eye);
  }
  return out;
}

std::vector<int> FrameRange::frames() const {
  std::vector<int> v;
  for (int f = first; f <= last; f += step) v.push_back(f);
  return v;
}

FrameRange parse_frame_range(const std::string& text) {
  auto bad = [&](const std::string& why) -> UsageError {
    return UsageError("--frames: '" + text + "': " + why +
                      " (use N, START-END or START-ENDxSTEP, e.g. 1-36x2)");
  };
  const char* p = text.data();
  const char* end = p + text.size();
  auto number = [&](int& out) {
    if (p == end || *p < '0' || *p > '9') throw bad("expected a frame number");
    const auto r = std::from_chars(p, end, out);
    if (r.ec != std::errc() || out > kMaxFrame)
      throw bad("frame numbers go up to " + std::to_string(kMaxFrame));
    p = r.ptr;
  };
  FrameRange fr;
  number(fr.first);
  fr.last = fr.first;
  const bool range = p != end && *p == '-';
  if (range) ++p, number(fr.last);
  if (range && p != end && *p == 'x') ++p, number(fr.step);
  if (p != end) throw bad("unexpected '" + std::string(p, end) + "'");
  if (fr.last < fr.first) throw bad("the end comes before the start");
  if (fr.step < 1) throw bad("the step must be at least 1");
  return fr;
}

namespace {
// [begin, end) of the last run of '#' in `name`; begin == end when none.
std::pair<size_t, size_t> hash_run(const std::string& name) {
  const size_t last = name.rfind('#');
  if (last == std::string::npos) return {0, 0};
  size_t first = last;
  while (first > 0 && name[first - 1] == '#') --first;
  return {first, last + 1};
}
}  // namespace

int frame_placeholder_width(const fs::path& pattern) {
  const auto [b, e] = hash_run(pattern.filename().string());
  return int(e - b);
}

fs::path frame_path(const fs::path& pattern, int frame) {
  std::string name = pattern.filename().string();
  const auto [b, e] = hash_run(name);
  if (b == e) return pattern;
  std::string num = std::to_string(frame);
  if (num.size() < e - b) num.insert(0, (e - b) - num.size(), '0');
  name.replace(b, e - b, num);
  return pattern.parent_path() / name;
}

}  // namespace pelt
