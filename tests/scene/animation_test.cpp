// Animation (scene/animation.h): frame ranges, '#' names, the turntable and keyframe cameras, the
// lights that follow the camera, and the scene keys' errors.
#include <pelt/core/error.h>
#include <pelt/scene/animation.h>
#include <pelt/scene/scene_desc.h>

#include <gtest/gtest.h>

namespace fs = std::filesystem;

namespace pelt {
namespace {

std::string error_of(const std::string& animation) {
  try {
    parse_scene_text(R"({"mesh": "m.obj", "animation": )" + animation + "}", "scene.json", "/base");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

AnimationDesc parse(const std::string& animation) {
  return parse_scene_text(R"({"mesh": "m.obj", "animation": )" + animation + "}", "scene.json", "/base")
      .animation;
}

Bounds unit_box() {
  Bounds b;
  b.min = Vec3(-1), b.max = Vec3(1);
  return b;
}

void expect_near(const Vec3& a, const Vec3& b, float tol = 1e-4f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

}  // namespace

TEST(FrameRange, ParsesTheForms) {
  EXPECT_EQ(parse_frame_range("7").frames(), std::vector<int>({7}));
  EXPECT_EQ(parse_frame_range("1-4").frames(), std::vector<int>({1, 2, 3, 4}));
  EXPECT_EQ(parse_frame_range("1-36x10").frames(), std::vector<int>({1, 11, 21, 31}));
  EXPECT_EQ(parse_frame_range("3-3x2").frames(), std::vector<int>({3}));
  for (const char* bad : {"", "a", "1-", "-3", "4-2", "1-4x0", "1-4x", "1x2", "1-4y2", "1 - 4", "99999999"}) {
    EXPECT_THROW(parse_frame_range(bad), UsageError) << bad;
  }
  try {
    parse_frame_range("4-2");
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--frames: '4-2': the end comes before the start"),
              std::string::npos)
        << e.what();
  }
}

TEST(FrameRange, HashesBecomeTheZeroPaddedFrame) {
  EXPECT_EQ(frame_path("out_####.png", 7), fs::path("out_0007.png"));
  EXPECT_EQ(frame_path("dir/f#.exr", 12), fs::path("dir/f12.exr"));
  EXPECT_EQ(frame_path("a##b###.png", 5), fs::path("a##b005.png"));     // the last run
  EXPECT_EQ(frame_path("out_##.png", 1234), fs::path("out_1234.png"));  // never cut
  EXPECT_EQ(frame_path("#dir/out.png", 3), fs::path("#dir/out.png"));   // the file name only
  EXPECT_EQ(frame_placeholder_width("out_####.png"), 4);
  EXPECT_EQ(frame_placeholder_width("out.png"), 0);
}

TEST(Animation, TurntableTurnsTheStillCameraAboutUp) {
  CameraDesc base;
  base.azimuth_deg = 20;
  AnimationDesc a = parse(R"({"camera": {"turntable": {"frames": 8}}})");
  ASSERT_EQ(a.path, CameraPath::Turntable);
  EXPECT_EQ(a.turntable.frames, 8);
  EXPECT_FLOAT_EQ(a.turntable.degrees, 360.0f);
  const Bounds b = unit_box();
  const Camera still = make_camera(base, b, 64, 64, 0.1f);
  expect_near(animated_camera(a, base, b, 64, 64, 0.1f, 1).eye, still.eye);  // frame 1: the still
  expect_near(animated_camera(a, base, b, 64, 64, 0.1f, 9).eye, still.eye);  // a full turn later
  CameraDesc quarter = base;
  quarter.azimuth_deg = 20 + 90;  // azimuth grows counter-clockwise about up
  expect_near(animated_camera(a, base, b, 64, 64, 0.1f, 3).eye, make_camera(quarter, b, 64, 64, 0.1f).eye);
  const Camera c = animated_camera(a, base, b, 64, 64, 0.1f, 2);
  EXPECT_NEAR(glm::length(c.eye - still.target), glm::length(still.eye - still.target), 1e-4f);
  EXPECT_NEAR(c.eye.y, still.eye.y, 1e-4f);  // the height above the axis is kept
  // Another axis, and a partial sweep.
  a = parse(R"({"camera": {"turntable": {"frames": 2, "degrees": 180, "axis": [0, 0, 1]}}})");
  const Camera half = animated_camera(a, base, b, 64, 64, 0.1f, 3);
  const Vec3 d0 = still.eye - still.target, d1 = half.eye - still.target;
  expect_near(d1, Vec3(-d0.x, -d0.y, d0.z));
}

TEST(Animation, KeyframesInterpolateLinearlyOrSmoothly) {
  const std::string keys =
      R"("keyframes": [{"frame": 1, "eye": [0, 0, 4], "target": [0, 0, 0], "fov_deg": 20},
                       {"frame": 11, "eye": [4, 0, 4]}, {"frame": 21, "eye": [4, 2, 4]}])";
  const AnimationDesc lin = parse(R"({"camera": {)" + keys + R"(, "interpolation": "linear"}})");
  const AnimationDesc smo = parse(R"({"camera": {)" + keys + "}}");
  EXPECT_EQ(smo.interpolation, Interpolation::Smooth);  // the default
  CameraDesc base;
  base.fov_deg = 40;
  const Bounds b = unit_box();
  auto eye = [&](const AnimationDesc& a, int f) { return animated_camera(a, base, b, 32, 32, 0.1f, f).eye; };
  for (const AnimationDesc* a : {&lin, &smo}) {  // both pass through the keys and hold outside them
    expect_near(eye(*a, 1), Vec3(0, 0, 4));
    expect_near(eye(*a, 11), Vec3(4, 0, 4));
    expect_near(eye(*a, 21), Vec3(4, 2, 4));
    expect_near(eye(*a, 0), Vec3(0, 0, 4));
    expect_near(eye(*a, 40), Vec3(4, 2, 4));
  }
  expect_near(eye(lin, 6), Vec3(2, 0, 4));
  expect_near(eye(lin, 16), Vec3(4, 1, 4));
  // Smooth: eases out of the first key (zero tangent) and carries on through the middle one.
  EXPECT_LT(eye(smo, 2).x, eye(lin, 2).x);
  // ... and passes through the middle key without a kink: its velocity there is the neighbouring
  // keys' difference over their frames, (4, 2, 0) / 20 a frame, where the linear path turns sharply.
  auto kink = [&](const AnimationDesc& a) {
    return glm::length((eye(a, 12) - eye(a, 11)) - (eye(a, 11) - eye(a, 10)));
  };
  expect_near(eye(smo, 12) - eye(smo, 10), Vec3(0.4f, 0.2f, 0.0f), 0.05f);
  EXPECT_LT(kink(smo), 0.15f);
  EXPECT_GT(kink(lin), 0.4f);
  // The field of view: keyed at 20 on the first frame, the camera's 40 on the keys without it.
  EXPECT_NEAR(animated_camera(lin, base, b, 32, 32, 0.1f, 6).fov_y, radians(30.0f), 1e-5f);
}

TEST(Animation, FollowingLightsTurnWithTheCamera) {
  CameraDesc base;
  const Bounds b = unit_box();
  const AnimationDesc a = parse(R"({"camera": {"turntable": {"frames": 4}}})");
  const Camera still = make_camera(base, b, 32, 32, 0.1f),
               quarter = animated_camera(a, base, b, 32, 32, 0.1f, 2);
  std::vector<LightDesc> lights(2);
  lights[0].direction = still.right;  // from the viewer's right
  lights[0].follow_camera = true;
  lights[1].direction = Vec3(0, 0, 1);
  const auto moved = lights_for_camera(lights, still, quarter);
  expect_near(moved[0].direction, quarter.right);  // still from the viewer's right
  expect_near(moved[1].direction, Vec3(0, 0, 1));  // fixed in the world
  expect_near(moved[0].position,
              quarter.eye + (quarter.right * glm::dot(lights[0].position - still.eye, still.right) +
                             quarter.up * glm::dot(lights[0].position - still.eye, still.up) -
                             quarter.forward * glm::dot(lights[0].position - still.eye, -still.forward)));
  EXPECT_TRUE(any_light_follows_camera(lights));
}

TEST(Animation, BadKeysAreNamed) {
  EXPECT_NE(error_of(R"({"camera": {"turntable": {"frames": 0}}})").find("animation.camera.turntable.frames"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"camera": {"turntable": {"axis": "down"}}})").find("animation.camera.turntable.axis"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          R"({"camera": {"keyframes": [{"frame": 2, "eye": [0, 0, 3]}, {"frame": 2, "eye": [1, 0, 3]}]}})")
          .find("animation.camera.keyframes.1.frame"),
      std::string::npos)
      << error_of(
             R"({"camera": {"keyframes": [{"frame": 2, "eye": [0, 0, 3]}, {"frame": 2, "eye": [1, 0, 3]}]}})");
  EXPECT_NE(error_of(R"({"camera": {"keyframes": [{"frame": 1}]}})").find("eye"), std::string::npos);
  EXPECT_NE(error_of(R"({"camera": {"keyframes": []}})").find("animation.camera.keyframes"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"camera": {"keyframes": [{"frame": 1, "eye": [0, 0, 3]}], "interpolation": "cubic"}})")
          .find("animation.camera.interpolation"),
      std::string::npos);
  EXPECT_NE(error_of(R"({"camera": {"turntable": {}, "keyframes": [{"frame": 1, "eye": [0, 0, 3]}]}})")
                .find("not both"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"camera": {"spin": 1}})").find("animation.camera.spin"), std::string::npos);
  try {
    parse_scene_text(R"({"mesh": "m.obj", "lights": [{"type": "environment", "follow_camera": true}]})",
                     "s.json", "/b");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("follow_camera"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(parse_scene_text(R"({"mesh": "m.obj", "lights": [{"follow_camera": true}]})", "s.json", "/b")
                  .lights[0]
                  .follow_camera);
}

}  // namespace pelt
