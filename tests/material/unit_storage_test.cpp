// Material unit folders: save -> load round trips, and every loader error with its message.
#include <pelt/core/error.h>
#include <pelt/core/rng.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/material/unit_storage.h>

#include <gtest/gtest.h>

#include "testing.h"

namespace fs = std::filesystem;

namespace pelt {

namespace {

using testing::TempDir;
using testing::write_text;

Image pattern(int w, int h, uint64_t seed) {
  Rng rng(seed);
  Image img(w, h, 2);
  for (float& v : img.data()) v = rng.uniform();
  return img;
}

MaterialUnit sample_unit(UnitKind kind) {
  MaterialUnit u;
  u.name = "sample";
  u.description = "three views";
  u.kind = kind;
  const float angles[3][2] = {{160, 0}, {90, 270}, {10, 45}};
  for (int i = 0; i < 3; ++i) {
    UnitView v;
    v.theta = radians(angles[i][0]);
    v.phi = kind == UnitKind::Anisotropic ? radians(angles[i][1]) : 0.0f;
    v.image = pattern(6 + i, 9, uint64_t(i));
    v.root = Vec2(0.5f, 0.1f * float(i));
    v.aspect = float(v.image.width()) / 9.0f;
    if (i == 1) {
      v.source = "photo.png";
      v.crop = {3, 4, 50, 60};
    }
    u.views.push_back(std::move(v));
  }
  u.finalize();
  return u;
}

// Expects load_unit(dir) to throw InputError with exactly `message`.
void expect_load_error(const fs::path& dir, const std::string& message) {
  try {
    load_unit(dir);
    ADD_FAILURE() << "no error, expected: " << message;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

// A unit folder with two valid images a.png, b.png and the given unit.json text.
fs::path unit_dir(const TempDir& tmp, const std::string& json) {
  const fs::path d = tmp / "u";
  fs::create_directories(d);
  if (!fs::exists(d / "a.png")) {  // once: images read by load_unit are inputs of this process
    write_png(d / "a.png", pattern(4, 4, 1));
    write_png(d / "b.png", pattern(4, 4, 2));
  }
  write_text(d / "unit.json", json);
  return d;
}

}  // namespace

TEST(UnitStorage, SaveLoadRoundTrip) {
  for (UnitKind kind : {UnitKind::Isotropic, UnitKind::Anisotropic}) {
    TempDir tmp;
    const MaterialUnit u = sample_unit(kind);
    save_unit(u, tmp / "unit");
    const MaterialUnit back = load_unit(tmp / "unit");
    EXPECT_EQ(back.name, "sample");
    EXPECT_EQ(back.description, "three views");
    EXPECT_EQ(back.kind, kind);
    ASSERT_EQ(back.views.size(), 3u);
    ASSERT_TRUE(back.finalized());
    for (size_t i = 0; i < 3; ++i) {
      const UnitView &a = u.views[i], &b = back.views[i];
      EXPECT_NEAR(a.theta, b.theta, 1e-5f);
      EXPECT_NEAR(a.phi, b.phi, 1e-5f);
      EXPECT_NEAR(a.root.x, b.root.x, 1e-4f);
      EXPECT_NEAR(a.root.y, b.root.y, 1e-4f);
      EXPECT_NEAR(a.aspect, b.aspect, 1e-4f);
      EXPECT_EQ(a.source, b.source);
      EXPECT_EQ(a.crop, b.crop);
      EXPECT_FALSE(b.file.empty());
      ASSERT_EQ(b.image.width(), a.image.width());
      ASSERT_EQ(b.image.height(), a.image.height());
      ASSERT_EQ(b.image.channels(), 2);
      for (size_t k = 0; k < a.image.data().size(); ++k) {
        // Gray goes through 8-bit sRGB, alpha through 8-bit linear.
        const bool alpha = k % 2 == 1;
        const float x = alpha ? a.image.data()[k] : linear_to_srgb(a.image.data()[k]);
        const float y = alpha ? b.image.data()[k] : linear_to_srgb(b.image.data()[k]);
        ASSERT_NEAR(x, y, 0.5f / 255.0f + 1e-5f) << i << " " << k;
      }
    }
    // A second round trip is exact: the 8-bit values are kept.
    save_unit(back, tmp / "again");
    const MaterialUnit again = load_unit(tmp / "again" / "unit.json");
    for (size_t i = 0; i < 3; ++i) EXPECT_EQ(again.views[i].image.data(), back.views[i].image.data());
    EXPECT_EQ(testing::read_text(tmp / "unit" / "unit.json"),
              testing::read_text(tmp / "again" / "unit.json"));
  }
}

TEST(UnitStorage, SaveReplacesOnlyUnitFoldersAndNeverAnInput) {
  TempDir tmp;
  const MaterialUnit u = sample_unit(UnitKind::Isotropic);
  // An existing folder that is not a unit is left alone.
  fs::create_directories(tmp / "notes");
  write_text(tmp / "notes" / "todo.txt", "keep me");
  try {
    save_unit(u, tmp / "notes");
    ADD_FAILURE() << "replaced a folder that is not a unit";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (tmp / "notes").string() +
                  ": exists and is not a material unit folder (no unit.json); refusing to replace it");
  }
  EXPECT_EQ(testing::read_text(tmp / "notes" / "todo.txt"), "keep me");
  // An earlier unit is replaced, leaving no stale image and no temporary folder.
  save_unit(u, tmp / "out");
  write_text(tmp / "out" / "stale.png", "x");
  save_unit(u, tmp / "out");
  EXPECT_FALSE(fs::exists(tmp / "out" / "stale.png"));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) entries += e.path().filename().string()[0] == '.';
  EXPECT_EQ(entries, 0);
  // A unit folder read by this run cannot be the output.
  const MaterialUnit loaded = load_unit(tmp / "out");
  try {
    save_unit(loaded, tmp / "out");
    ADD_FAILURE() << "overwrote an input";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind((tmp / "out").string() + ": holds ", 0), 0u) << msg;
    EXPECT_NE(msg.find(", an input of this run; refusing to replace the folder"), std::string::npos) << msg;
  }
  EXPECT_TRUE(fs::exists(tmp / "out" / "unit.json"));
  // A missing parent folder.
  try {
    save_unit(u, tmp / "no" / "such" / "unit");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (tmp / "no" / "such" / "unit").string() + ": its parent folder does not exist");
  }
}

TEST(UnitStorage, LoaderErrorsNameTheFileAndKey) {
  TempDir tmp;
  const std::string good_views =
      R"("views": [{"image": "a.png", "theta_deg": 160}, {"image": "b.png", "theta_deg": 90}])";
  auto json = [&](const std::string& body) { return "{" + body + "}"; };
  const fs::path d = tmp / "u";
  const std::string uj = (d / "unit.json").string();

  expect_load_error(tmp / "nothing", (tmp / "nothing").string() + ": no such material unit folder");
  fs::create_directories(tmp / "empty");
  expect_load_error(tmp / "empty", (tmp / "empty" / "unit.json").string() + ": no such file");

  unit_dir(tmp, "{\"kind\": \"isotropic\",\n \"views\": [}");
  try {
    load_unit(d);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(uj + ": invalid JSON: parse error at line 2", 0), 0u) << e.what();
  }
  unit_dir(tmp, "[1, 2]");
  expect_load_error(d, uj + ": expected a JSON object, got [1,2]");
  unit_dir(tmp, json(good_views));
  expect_load_error(d, uj + ": kind: expected one of isotropic, anisotropic, got nothing");
  unit_dir(tmp, json(R"("kind": "fuzzy", )" + good_views));
  expect_load_error(d, uj + ": kind: expected one of isotropic, anisotropic, got \"fuzzy\"");
  unit_dir(tmp, json(R"("kind": "isotropic")"));
  expect_load_error(d, uj + ": views: expected an array of view objects, got nothing");
  unit_dir(tmp, json(R"("kind": "isotropic", "views": [])"));
  expect_load_error(d, uj + ": views: expected an array of at least one view object, got []");
  unit_dir(tmp, json(R"("kind": "isotropic", "views": [3])"));
  expect_load_error(d, uj + ": views.0: expected an object, got 3");
  unit_dir(tmp, json(R"("kind": "isotropic", "colour": "red", )" + good_views));
  expect_load_error(d, uj + ": colour: unknown key (known keys: description, kind, name, version, views)");
  unit_dir(tmp, json(R"("kind": "isotropic", "version": 2, )" + good_views));
  expect_load_error(d, uj + ": version: expected an integer in [1, 1], got 2");
  unit_dir(tmp, json(R"("kind": "isotropic", "views": [{"theta_deg": 90}])"));
  expect_load_error(d, uj + ": views.0.image: expected an image file name, got nothing");
  unit_dir(tmp, json(R"("kind": "isotropic", "views": [{"image": "a.png"}])"));
  expect_load_error(d, uj + ": views.0.theta_deg: expected a number in [0, 180], got nothing");
  unit_dir(
      tmp,
      json(
          R"("kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 90}, {"image": "b.png", "theta_deg": 200}])"));
  expect_load_error(d, uj + ": views.1.theta_deg: expected a number in [0, 180], got 200");
  unit_dir(tmp,
           json(R"("kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 90, "phi_deg": 10}])"));
  expect_load_error(d, uj + ": views.0.phi_deg: only anisotropic units have phi_deg (kind is isotropic)");
  unit_dir(tmp, json(R"("kind": "anisotropic", "views": [{"image": "a.png", "theta_deg": 90}])"));
  expect_load_error(d, uj + ": views.0.phi_deg: expected a number in [0, 360], got nothing");
  unit_dir(
      tmp,
      json(R"("kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 90, "root": [0.5, 0.1, 3]}])"));
  expect_load_error(d, uj + ": views.0.root: expected an array of 2 numbers in [0, 1], got [0.5,0.1,3]");
  unit_dir(
      tmp,
      json(R"("kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 90, "root": [0.5, 1.5]}])"));
  expect_load_error(d, uj + ": views.0.root: expected an array of 2 numbers in [0, 1], got [0.5,1.5]");
  unit_dir(tmp, json(R"("kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 90, "aspect": 0}])"));
  expect_load_error(d, uj + ": views.0.aspect: expected a number in [0.001, 1000], got 0");
  unit_dir(
      tmp,
      json(R"("kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 90, "crop": [1, 2, 0, 4]}])"));
  expect_load_error(d, uj + ": views.0.crop: expected [x, y, width, height] in pixels, got [1,2,0,4]");
  unit_dir(tmp, json(R"("kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 90, "tint": 1}])"));
  expect_load_error(
      d, uj + ": views.0.tint: unknown key (known keys: aspect, crop, image, root, source, theta_deg)");

  // Duplicate views.
  unit_dir(
      tmp,
      json(
          R"("kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 90}, {"image": "b.png", "theta_deg": 40}, {"image": "b.png", "theta_deg": 90}])"));
  expect_load_error(d, uj + ": views.2: duplicate view: same direction as views.0 (theta_deg 90)");
  unit_dir(
      tmp,
      json(
          R"("kind": "anisotropic", "views": [{"image": "a.png", "theta_deg": 90, "phi_deg": 0}, {"image": "b.png", "theta_deg": 90, "phi_deg": 360}])"));
  expect_load_error(d,
                    uj + ": views.1: duplicate view: same direction as views.0 (theta_deg 90, phi_deg 360)");
  unit_dir(
      tmp,
      json(
          R"("kind": "anisotropic", "views": [{"image": "a.png", "theta_deg": 0, "phi_deg": 0}, {"image": "b.png", "theta_deg": 0, "phi_deg": 90}])"));
  expect_load_error(d, uj + ": views.1: duplicate view: same direction as views.0 (theta_deg 0, phi_deg 90)");

  // Images: missing, unreadable, without alpha.
  unit_dir(
      tmp,
      json(
          R"("kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 90}, {"image": "gone.png", "theta_deg": 40}])"));
  expect_load_error(d, (d / "gone.png").string() + ": no such file (image of views.1 in " + uj + ")");
  unit_dir(tmp, json(R"("kind": "isotropic", "views": [{"image": "junk.png", "theta_deg": 90}])"));
  write_text(d / "junk.png", "this is not a picture");
  try {
    load_unit(d);
    ADD_FAILURE();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind((d / "junk.png").string() + ": not a readable PNG/JPEG image (", 0), 0u) << m;
    EXPECT_NE(m.find(") (image of views.0 in " + uj + ")"), std::string::npos) << m;
  }
  unit_dir(tmp, json(R"("kind": "isotropic", "views": [{"image": "gray.png", "theta_deg": 90}])"));
  write_png(d / "gray.png", Image(3, 3, 1, 0.5f));
  expect_load_error(
      d, (d / "gray.png").string() +
             ": has no alpha channel; a unit image is gray + alpha or RGBA (image of views.0 in " + uj + ")");
  unit_dir(tmp, json(R"("kind": "isotropic", "views": [{"image": "sub", "theta_deg": 90}])"));
  fs::create_directories(d / "sub");
  expect_load_error(d,
                    (d / "sub").string() + ": is a folder, expected a file (image of views.0 in " + uj + ")");
}

TEST(UnitStorage, DefaultsAndRgbaImages) {
  TempDir tmp;
  const fs::path d = tmp / "mine";
  fs::create_directories(d);
  Image rgba(6, 3, 4, 1.0f);
  rgba.at(0, 0, 0) = 0.0f;
  write_png(d / "v.png", rgba);
  write_text(d / "unit.json", R"({"kind": "isotropic", "views": [{"image": "v.png", "theta_deg": 45}]})");
  const MaterialUnit u = load_unit(d);
  EXPECT_EQ(u.name, "mine");  // the folder's name
  ASSERT_EQ(u.views.size(), 1u);
  EXPECT_EQ(u.views[0].root, Vec2(0.5f, 0.0f));
  EXPECT_FLOAT_EQ(u.views[0].aspect, 2.0f);
  EXPECT_EQ(u.views[0].image.channels(), 2);
  EXPECT_NEAR(u.views[0].image.at(0, 0, 0), gray_from_rgb(0.0f, 1.0f, 1.0f), 1e-3f);
}

}  // namespace pelt

namespace pelt {

TEST(UnitStorage, BundledUnitsLoad) {
  const fs::path units = testing::data_dir() / "units";
  const MaterialUnit fur = load_unit(units / "fur");
  EXPECT_EQ(fur.name, "fur");
  EXPECT_EQ(fur.kind, UnitKind::Isotropic);
  ASSERT_EQ(fur.views.size(), 5u);
  const float paper[] = {160, 130, 90, 40, 10};  // §5
  for (size_t i = 0; i < 5; ++i) EXPECT_NEAR(degrees(fur.views[i].theta), paper[i], 1e-3f);
  for (const char* name : {"carpet", "towel"}) {
    const MaterialUnit u = load_unit(units / name);
    EXPECT_EQ(u.name, name);
    EXPECT_EQ(u.views.size(), 5u);
  }
  const MaterialUnit aniso = load_unit(units / "fur_aniso");
  EXPECT_EQ(aniso.kind, UnitKind::Anisotropic);
  EXPECT_EQ(aniso.views.size(), 20u);
}

}  // namespace pelt

namespace pelt {

// unit.normalize=view: every view's alpha-weighted mean gray becomes 1, its alpha and the
// relative gray (strand contrast) unchanged, and the texture rebuilt from the new images.
TEST(UnitStorage, NormalizeViewGrayMakesEachViewAMeanOneModulation) {
  MaterialUnit u = load_unit(testing::data_dir() / "units" / "fur");
  const MaterialUnit before = u;
  const std::vector<float> f = normalize_view_gray(u);
  ASSERT_EQ(f.size(), u.views.size());
  auto mean = [](const Image& img) {
    double ga = 0, a = 0;
    for (size_t i = 0; i + 1 < img.data().size(); i += 2)
      ga += double(img.data()[i]) * img.data()[i + 1], a += img.data()[i + 1];
    return ga / a;
  };
  for (size_t v = 0; v < u.views.size(); ++v) {
    EXPECT_NEAR(mean(u.views[v].image), 1.0, 1e-4) << v;
    EXPECT_NEAR(f[v] * mean(before.views[v].image), 1.0, 1e-4) << v;
    EXPECT_GT(f[v], 1.2f) << "the bundled unit's views are darker than mean 1";
    for (size_t i = 1; i < u.views[v].image.data().size(); i += 97 * 2) {
      EXPECT_EQ(u.views[v].image.data()[i], before.views[v].image.data()[i]);  // alpha
      EXPECT_NEAR(u.views[v].image.data()[i - 1], f[v] * before.views[v].image.data()[i - 1], 1e-5f);
    }
    // The texture's level 0 holds the new gray.
    const GrayAlpha s = u.texture.sample(int(v), 0.5f, 0.3f, 0.0f);
    const GrayAlpha s0 = before.texture.sample(int(v), 0.5f, 0.3f, 0.0f);
    EXPECT_NEAR(s.alpha, s0.alpha, 1e-6f);
    if (s0.alpha > 0.01f) {
      EXPECT_NEAR(s.gray, f[v] * s0.gray, 1e-4f);
    }
  }
}

}  // namespace pelt
