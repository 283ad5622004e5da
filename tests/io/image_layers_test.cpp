// Multi-layer EXR and image metadata (io/image_layers.h): channels and attributes read back
// through OpenEXR, PNG text chunks read back.
#include <pelt/core/error.h>
#include <pelt/io/image_io.h>
#include <pelt/io/image_layers.h>

#include <gtest/gtest.h>

#include "testing.h"

namespace fs = std::filesystem;
namespace pt = pelt::testing;

namespace pelt {

TEST(ImageLayers, ExrLayersReadBackByName) {
  pt::TempDir tmp;
  Image rgba(5, 3, 4), depth(5, 3, 1);
  for (size_t i = 0; i < rgba.data().size(); ++i) rgba.data()[i] = 0.01f * float(i) + 0.001f;
  for (size_t i = 0; i < depth.data().size(); ++i) depth.data()[i] = 1000.0f + float(i) / 3.0f;
  const ImageMetadata meta{{"pelt.scene", "s.json"}, {"Software", "pelt test"}};
  for (ExrPrecision p : {ExrPrecision::Float, ExrPrecision::Half}) {
    const fs::path path = tmp / (p == ExrPrecision::Half ? "h.exr" : "f.exr");
    write_exr_layers(path, {{&rgba, {"R", "G", "B", "A"}}, {&depth, {"depth.Z"}}}, p, meta);
    EXPECT_EQ(read_exr_channel_names(path), std::vector<std::string>({"A", "B", "G", "R", "depth.Z"}));
    EXPECT_EQ(exr_channel_is_half(path, "depth.Z"), p == ExrPrecision::Half);
    const Image z = read_exr_channel(path, "depth.Z"), g = read_exr_channel(path, "G");
    const float tol = p == ExrPrecision::Half ? 0.5f : 0.0f;  // half: 11 bits; 1000 + x to 0.5
    for (size_t i = 0; i < z.data().size(); ++i) {
      EXPECT_NEAR(z.data()[i], depth.data()[i], tol);
      EXPECT_NEAR(g.data()[i], rgba.data()[i * 4 + 1], p == ExrPrecision::Half ? 1e-3f : 0.0f);
    }
    const ImageMetadata back = read_exr_metadata(path);
    for (const auto& kv : meta) EXPECT_NE(std::find(back.begin(), back.end(), kv), back.end()) << kv.first;
    const Image main = read_image(path);  // the plain R, G, B, A are the main image
    EXPECT_EQ(main.channels(), 4);
  }
  EXPECT_THROW(read_exr_channel(tmp / "f.exr", "pointid"), InputError);
}

TEST(ImageLayers, PngTextChunksReadBack) {
  pt::TempDir tmp;
  Image img(4, 4, 4, 0.5f);
  const ImageMetadata meta{
      {"Software", "pelt 1.0"}, {"pelt.overrides", "a.b=1 c=2"}, {"pelt.scene", "f\xc3\xbcr.json"}};
  write_image(tmp / "a.png", img, ExrPrecision::Float, meta);
  EXPECT_EQ(read_png_text(tmp / "a.png"), meta);  // the UTF-8 one as iTXt
  const Image back = read_image(tmp / "a.png");   // still a PNG every reader opens
  EXPECT_EQ(back.width(), 4);
  EXPECT_NEAR(back.at(1, 1, 3), 0.5f, 1.0f / 255);
  EXPECT_THROW(write_image(tmp / "b.png", img, ExrPrecision::Float, {{"", "x"}}), InputError);
  EXPECT_FALSE(fs::exists(tmp / "b.png"));
}

}  // namespace pelt
