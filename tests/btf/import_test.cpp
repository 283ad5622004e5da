// Importing measured BTF sets: UBO2003/ATRIUM names in a folder and in a zip (stored and
// deflated entries, JPEG and PNG), UTIA per-view folders (PNG and EXR), malformed sets, and the
// `pelt btf` command line end to end.
#include <gtest/gtest.h>

#include <pelt/btf/import.h>
#include <pelt/btf/pbtf.h>
#include <pelt/btf/zip.h>
#include <pelt/core/error.h>
#include <pelt/core/image.h>
#include <pelt/io/image_io.h>

#include <stb/stb_image_write.h>
#include <zlib.h>

#include "input_error.h"
#include "testing.h"

#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace pelt {
namespace {

// The set the tests write: 3 views x 4 lights, each image one known 8-bit sRGB colour.
const std::vector<HemiDirection> kViews{{0, 0}, {30, 0}, {30, 180}};
const std::vector<HemiDirection> kLights{{0, 0}, {45, 90}, {45, 270}, {60, 0}};

std::array<uint8_t, 3> code(int v, int l) {
  return {uint8_t(10 + 60 * v + 9 * l), uint8_t(100 + 30 * l), uint8_t(220 - 50 * v)};
}

std::string num(float a) {
  char b[16];
  std::snprintf(b, sizeof b, "%03d", int(a));
  return b;
}

std::string ubo_name(int v, int l, const std::string& sep, const std::string& ext) {
  return "tl" + num(kLights[l].theta_deg) + sep + "pl" + num(kLights[l].phi_deg) + sep + "tv" +
         num(kViews[v].theta_deg) + sep + "pv" + num(kViews[v].phi_deg) + ext;
}

Image flat_image(std::array<uint8_t, 3> c, int size = 8) {
  Image img(size, size, 3);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      for (int ch = 0; ch < 3; ++ch) img.at(x, y, ch) = srgb8_to_linear(c[size_t(ch)]);
    }
  }
  return img;
}

void write_cb(void* ctx, void* data, int size) {
  static_cast<std::string*>(ctx)->append(static_cast<char*>(data), size_t(size));
}

std::string jpeg_bytes(std::array<uint8_t, 3> c, int size = 8) {
  std::vector<uint8_t> px(size_t(size) * size * 3);
  for (size_t i = 0; i < px.size(); ++i) px[i] = c[i % 3];
  std::string out;
  stbi_write_jpg_to_func(write_cb, &out, size, size, 3, px.data(), 100);
  return out;
}

// A zip archive of `files`; entries with deflate = true are compressed with raw deflate.
struct ZipFile {
  std::string name, data;
  bool deflate = false;
};
std::string make_zip(const std::vector<ZipFile>& files) {
  auto u16 = [](std::string& s, uint32_t v) {
    s.push_back(char(v & 0xff)), s.push_back(char((v >> 8) & 0xff));
  };
  auto u32 = [&](std::string& s, uint32_t v) { u16(s, v & 0xffff), u16(s, v >> 16); };
  std::string out, cd;
  for (const ZipFile& f : files) {
    std::string packed = f.data;
    if (f.deflate) {
      z_stream z{};
      deflateInit2(&z, 9, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
      packed.assign(deflateBound(&z, uLong(f.data.size())), '\0');
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(f.data.data()));
      z.avail_in = uInt(f.data.size());
      z.next_out = reinterpret_cast<Bytef*>(packed.data());
      z.avail_out = uInt(packed.size());
      EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
      packed.resize(z.total_out);
      deflateEnd(&z);
    }
    const uint32_t crc =
        uint32_t(crc32(0, reinterpret_cast<const Bytef*>(f.data.data()), uInt(f.data.size())));
    const uint32_t offset = uint32_t(out.size());
    const uint16_t method = f.deflate ? 8 : 0;
    u32(out, 0x04034b50), u16(out, 20), u16(out, 0), u16(out, method), u16(out, 0), u16(out, 0x21);
    u32(out, crc), u32(out, uint32_t(packed.size())), u32(out, uint32_t(f.data.size()));
    u16(out, uint32_t(f.name.size())), u16(out, 0);
    out += f.name + packed;
    u32(cd, 0x02014b50), u16(cd, 20), u16(cd, 20), u16(cd, 0), u16(cd, method), u16(cd, 0), u16(cd, 0x21);
    u32(cd, crc), u32(cd, uint32_t(packed.size())), u32(cd, uint32_t(f.data.size()));
    u16(cd, uint32_t(f.name.size())), u16(cd, 0), u16(cd, 0), u16(cd, 0), u16(cd, 0), u32(cd, 0),
        u32(cd, offset);
    cd += f.name;
  }
  const uint32_t cd_offset = uint32_t(out.size());
  out += cd;
  u32(out, 0x06054b50), u16(out, 0), u16(out, 0), u16(out, uint32_t(files.size())),
      u16(out, uint32_t(files.size()));
  u32(out, uint32_t(cd.size())), u32(out, cd_offset), u16(out, 0);
  return out;
}

// Writes the test set as PNGs into `dir` (UBO names with `sep`).
void write_ubo_png_set(const fs::path& dir, const std::string& sep = " ") {
  fs::create_directories(dir);
  for (int v = 0; v < 3; ++v) {
    for (int l = 0; l < 4; ++l) write_png(dir / ubo_name(v, l, sep, ".png"), flat_image(code(v, l)));
  }
}

int view_index(const LowPassBtf& b, const HemiDirection& d) {
  for (int i = 0; i < b.view_count(); ++i) {
    if (b.views()[i].theta_deg == d.theta_deg && b.views()[i].phi_deg == d.phi_deg) return i;
  }
  return -1;
}
int light_index(const LowPassBtf& b, const HemiDirection& d) {
  for (int i = 0; i < b.light_count(); ++i) {
    if (b.lights()[i].theta_deg == d.theta_deg && b.lights()[i].phi_deg == d.phi_deg) return i;
  }
  return -1;
}

// The imported BTF holds every image's colour (linear) at every texel, within `tol`.
void expect_set(const LowPassBtf& b, float tol) {
  ASSERT_EQ(b.view_count(), 3);
  ASSERT_EQ(b.light_count(), 4);
  for (int v = 0; v < 3; ++v) {
    for (int l = 0; l < 4; ++l) {
      const int vi = view_index(b, kViews[v]), li = light_index(b, kLights[l]);
      ASSERT_GE(vi, 0);
      ASSERT_GE(li, 0);
      const auto c = code(v, l);
      for (int j = 0; j < b.k(); ++j) {
        for (int i = 0; i < b.k(); ++i) {
          const Vec3 s = b.sample(i, j, vi, li);
          EXPECT_NEAR(s.x, srgb8_to_linear(c[0]), tol) << "view " << v << " light " << l;
          EXPECT_NEAR(s.y, srgb8_to_linear(c[1]), tol);
          EXPECT_NEAR(s.z, srgb8_to_linear(c[2]), tol);
        }
      }
      // Interpolation is exact at the samples.
      const Vec3 e = b.eval(Vec2(0.1f, 0.7f), kViews[v].vector(), kLights[l].vector());
      EXPECT_NEAR(e.y, srgb8_to_linear(c[1]), tol);
    }
  }
}

std::string import_error(const fs::path& src, int k = 1) {
  return testing::input_error([&] { import_btf(src, BtfImportOptions{k}); }, "accepted");
}

TEST(ParseName, UboAndUtiaNames) {
  auto n = parse_btf_image_name("tl015 pl000 tv030 pv060");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->light.theta_deg, 15);
  EXPECT_EQ(n->light.phi_deg, 0);
  EXPECT_EQ(n->view.theta_deg, 30);
  EXPECT_EQ(n->view.phi_deg, 60);
  n = parse_btf_image_name("tl075_pl345_tv000_pv000");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->light.phi_deg, 345);
  std::string why;
  EXPECT_FALSE(parse_btf_image_name("tl015 pl000 tv030", &why));
  EXPECT_EQ(why, "expected a space or '_' before 'pv'");
  // Lights may be sampled below the horizon (to 150 degrees), views not.
  n = parse_btf_image_name("tl110 pl015 tv030 pv000");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->light.theta_deg, 110);
  EXPECT_FALSE(parse_btf_image_name("tl155 pl000 tv030 pv000", &why));
  EXPECT_EQ(why, "light elevation 155 is beyond 150 degrees");
  EXPECT_FALSE(parse_btf_image_name("tl015 pl000 tv095 pv000", &why));
  EXPECT_EQ(why, "view elevation 95 is beyond 90 degrees");
  EXPECT_FALSE(parse_btf_image_name("tl015 pl000 tv030 pv360", &why));
  EXPECT_EQ(why, "view azimuth 360 is not below 360 degrees");
  EXPECT_FALSE(parse_btf_image_name("tl015 pl000 tv030 pv060 copy", &why));
  EXPECT_EQ(why, "unexpected ' copy' after the view azimuth");
  EXPECT_FALSE(parse_btf_image_name("image0001", &why));
}

TEST(Import, UboFolderOfPngsReproducesTheValues) {
  testing::TempDir tmp;
  write_ubo_png_set(tmp / "set");
  testing::write_text(tmp / "set" / "README.txt", "not an image\n");
  BtfImportReport r;
  const LowPassBtf b = import_btf(tmp / "set", BtfImportOptions{1}, &r);
  expect_set(b, 1e-6f);
  EXPECT_EQ(r.layout, "UBO2003/ATRIUM");
  EXPECT_EQ(r.container, "folder");
  EXPECT_EQ(r.images, 12u);
  EXPECT_EQ(r.width, 8);
  EXPECT_EQ(r.raw_bytes, 12u * 8 * 8 * 3);
  EXPECT_EQ(r.ignored_files, 1u);
  // Sorted tables: views by (theta, phi).
  EXPECT_EQ(b.views()[2].phi_deg, 180);
  const LowPassBtf b4 = import_btf(tmp / "set", BtfImportOptions{4});
  expect_set(b4, 1e-5f);
}

TEST(Import, ZipOfJpegsStoredAndDeflated) {
  testing::TempDir tmp;
  std::vector<ZipFile> files;
  files.push_back({"wool/", "", false});  // a folder entry
  for (int v = 0; v < 3; ++v) {
    for (int l = 0; l < 4; ++l)
      files.push_back(
          {"wool/" + ubo_name(v, l, v == 1 ? "_" : " ", ".jpg"), jpeg_bytes(code(v, l)), v == 2 && l == 3});
  }
  files.push_back({"__MACOSX/wool/._x.jpg", "junk", false});
  testing::write_text(tmp / "wool.zip", make_zip(files));
  {
    ZipReader z(tmp / "wool.zip");
    ASSERT_EQ(z.entries().size(), files.size());
    EXPECT_EQ(z.entries().back().method, 0);
    EXPECT_EQ(z.entries()[12].method, 8);
    EXPECT_EQ(z.read(z.entries()[12]), files[12].data);
  }
  BtfImportReport r;
  const LowPassBtf b = import_btf(tmp / "wool.zip", BtfImportOptions{2}, &r);
  EXPECT_EQ(r.container, "zip");
  EXPECT_EQ(r.images, 12u);
  // JPEG at quality 100 of a flat colour: within two 8-bit steps.
  expect_set(b, 0.02f);
}

TEST(Import, UtiaFoldersOfPngAndExr) {
  testing::TempDir tmp;
  for (int v = 0; v < 3; ++v) {
    const fs::path folder = tmp / "utia" / ("tv" + num(kViews[v].theta_deg) + "_pv" + num(kViews[v].phi_deg));
    fs::create_directories(folder);
    for (int l = 0; l < 4; ++l) {
      if (v == 1)
        write_exr(folder / ubo_name(v, l, "_", ".exr"), flat_image(code(v, l)));
      else
        write_png(folder / ubo_name(v, l, "_", ".png"), flat_image(code(v, l)));
    }
  }
  BtfImportReport r;
  const LowPassBtf b = import_btf(tmp / "utia", BtfImportOptions{1}, &r);
  EXPECT_EQ(r.layout, "UTIA");
  expect_set(b, 1e-6f);
  // An image in the wrong view folder.
  write_png(tmp / "utia" / "tv000_pv000" / ubo_name(1, 0, "_", ".png"), flat_image(code(0, 0)));
  EXPECT_EQ(import_error(tmp / "utia"),
            (tmp / "utia" / "tv000_pv000" / ubo_name(1, 0, "_", ".png")).string() +
                ": lies in the folder of view (theta 0, phi 0) but its name says view "
                "(theta 30, phi 0)");
}

TEST(Import, MalformedSetsAreRefusedNamingTheImage) {
  // Each case writes a fresh set: pelt never writes over a file it has read.
  testing::TempDir tmp;
  int n = 0;
  auto fresh = [&] {
    const fs::path set = tmp / ("set" + std::to_string(n++));
    write_ubo_png_set(set);
    return set;
  };
  fs::path set = fresh();
  EXPECT_EQ(import_error(set), "accepted");
  // Missing image.
  set = fresh();
  fs::remove(set / ubo_name(2, 1, " ", ".png"));
  EXPECT_EQ(import_error(set),
            set.string() + ": incomplete set: 1 of the 4 lights x 3 views = 12 images are missing: '" +
                ubo_name(2, 1, " ", ".png") + "'");
  // Duplicate: the same pair under two names.
  set = fresh();
  write_png(set / ubo_name(1, 2, "_", ".png"), flat_image(code(1, 2)));
  EXPECT_EQ(import_error(set),
            set.string() + ": two images for light (theta 45, phi 270) and view (theta 30, phi 0): '" +
                (set / ubo_name(1, 2, " ", ".png")).string() + "' and '" +
                (set / ubo_name(1, 2, "_", ".png")).string() + "'");
  // Unreadable image.
  set = fresh();
  testing::write_text(set / ubo_name(2, 3, " ", ".png"), "this is not a PNG");
  const std::string unreadable = import_error(set);
  EXPECT_EQ(
      unreadable.rfind((set / ubo_name(2, 3, " ", ".png")).string() + ": not a readable PNG/JPEG image", 0),
      0u)
      << unreadable;
  // Mismatched sizes.
  set = fresh();
  write_png(set / ubo_name(2, 3, " ", ".png"), flat_image(code(2, 3), 4));
  EXPECT_EQ(import_error(set), (set / ubo_name(2, 3, " ", ".png")).string() + ": is 4 x 4 pixels, but '" +
                                   (set / ubo_name(0, 0, " ", ".png")).string() +
                                   "' is 8 x 8: the images' texel grids must agree");
  // A bad name.
  set = fresh();
  write_png(set / "tl015 pl000 tv030.png", flat_image(code(0, 0)));
  EXPECT_EQ(import_error(set),
            (set / "tl015 pl000 tv030.png").string() +
                ": not a BTF image name: expected a space or '_' before 'pv' (expected 'tl{theta} "
                "pl{phi} tv{theta} pv{phi}', e.g. 'tl015 pl000 tv030 pv060.jpg')");
  // Two names for one direction (theta 0 at two azimuths).
  set = fresh();
  write_png(set / "tl000 pl090 tv000 pv000.png", flat_image(code(0, 0)));
  const std::string same = import_error(set);
  EXPECT_NE(same.find(": light directions (theta 0, phi 0) and (theta 0, phi 90) are the same direction"),
            std::string::npos)
      << same;
  // K larger than the images.
  set = fresh();
  EXPECT_EQ(import_error(set, 16), set.string() + ": low-pass size K = 16 exceeds the images' 8 x 8 texels");
  // Nothing to import.
  fs::create_directories(tmp / "empty");
  EXPECT_NE(import_error(tmp / "empty").find(": no BTF images found"), std::string::npos);
  EXPECT_EQ(import_error(tmp / "nothere"), (tmp / "nothere").string() + ": no such file or folder");
}

TEST(Import, DamagedZipsAreRefused) {
  testing::TempDir tmp;
  testing::write_text(tmp / "no.zip", "this is not a zip archive at all");
  EXPECT_EQ(import_error(tmp / "no.zip"),
            (tmp / "no.zip").string() + ": not a zip archive (no end-of-central-directory record)");
  std::vector<ZipFile> files;
  for (int v = 0; v < 3; ++v) {
    for (int l = 0; l < 4; ++l) files.push_back({ubo_name(v, l, " ", ".jpg"), jpeg_bytes(code(v, l)), false});
  }
  std::string zip = make_zip(files);
  // Flip a byte inside the first entry's data (after its 30-byte header and name).
  zip[30 + files[0].name.size() + 100] ^= 0x55;
  testing::write_text(tmp / "bad.zip", zip);
  EXPECT_EQ(import_error(tmp / "bad.zip"),
            (tmp / "bad.zip").string() + ":" + files[0].name + ": CRC-32 mismatch: the entry is damaged");
}

TEST(Import, ZipReaderSurvivesEveryByteFlip) {
  // Any damage is either harmless (a date, say) or an InputError; never a crash or a hang.
  testing::TempDir tmp;
  const std::string zip = make_zip({{"a/tl000 pl000 tv000 pv000.png", std::string(40, 'x'), false},
                                    {"b.png", std::string(300, 'y') + "abc", true}});
  size_t refused = 0;
  for (size_t i = 0; i < zip.size(); ++i) {
    std::string bad = zip;
    bad[i] = char(uint8_t(bad[i]) ^ 0x5a);
    const fs::path p = tmp / "z" += std::to_string(i) + ".zip";
    testing::write_text(p, bad);
    try {
      ZipReader z(p);
      for (const ZipEntry& e : z.entries()) z.read(e);
    } catch (const InputError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, zip.size() / 3);  // all data, sizes, offsets and signatures are checked
}

TEST(Cli, BtfImportInfoEvalTable) {
  testing::TempDir tmp;
  write_ubo_png_set(tmp / "set");
  const std::string out = (tmp / "set.pbtf").string();
  auto r =
      testing::run_pelt("btf import '" + (tmp / "set").string() + "' -o '" + out + "' --lowpass 2 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("12 images, 3 views x 4 lights, 8 x 8 texels each"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("before:   2,304 bytes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("after:    288 bytes (288 B) as float16 at K = 2"), std::string::npos) << r.out;
  r = testing::run_pelt("btf info '" + out + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("views:       3 directions; theta (azimuths): 0 (1), 30 (2)"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("lights:      4 directions; theta (azimuths): 0 (1), 45 (2), 60 (1)"),
            std::string::npos);
  EXPECT_NE(r.out.find("texels:      2 x 2 (K = 2)"), std::string::npos);
  EXPECT_NE(r.out.find("float16"), std::string::npos);
  // Exact at a sample: view (30, 180), light (60, 0) is code(2, 3).
  r = testing::run_pelt("btf eval '" + out + "' --view 30,180 --light 60,0 --uv 0.2,0.9");
  ASSERT_EQ(r.status, 0) << r.err;
  float rgb[3];
  ASSERT_EQ(std::sscanf(r.out.c_str(), "%f %f %f", &rgb[0], &rgb[1], &rgb[2]), 3) << r.out;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgb[c], srgb8_to_linear(code(2, 3)[size_t(c)]), 1e-3f);
  r = testing::run_pelt("btf eval '" + out + "' --view 30 --light 60,0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--view: expected two numbers 'A,B', got '30'"), std::string::npos) << r.err;
  r = testing::run_pelt("btf eval '" + out + "' --view 10,0 --light 100,0");  // light below the horizon
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "0.000000 0.000000 0.000000\n");
  r = testing::run_pelt("btf table '" + out + "' -o '" + (tmp / "t.png").string() + "' --cell 4");
  ASSERT_EQ(r.status, 0) << r.err;
  const Image t = read_image(tmp / "t.png");
  EXPECT_EQ(t.width(), 4 * 4 + 2);
  EXPECT_EQ(t.height(), 3 * 4 + 1);
  // Garbage is exit 2 naming the file; import errors too.
  testing::write_text(tmp / "junk.pbtf", "junk");
  r = testing::run_pelt("btf info '" + (tmp / "junk.pbtf").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "junk.pbtf").string() +
                       ": not a .pbtf file (wrong magic bytes, file too short)\n");
  fs::remove(tmp / "set" / ubo_name(0, 0, " ", ".png"));
  r = testing::run_pelt("btf import '" + (tmp / "set").string() + "' -o '" + (tmp / "x.pbtf").string() +
                        "' -q");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("incomplete set: 1 of the 4 lights x 3 views"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "x.pbtf"));
}

}  // namespace
}  // namespace pelt
