#include <pelt/io/image_io.h>

#include <pelt/core/bytes.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/hdr.h>
#include <pelt/io/image_layers.h>

#include <ImfArray.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <utility>

namespace fs = std::filesystem;

namespace pelt {
namespace {

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

bool is_exr_bytes(const std::string& bytes) {
  return bytes.size() >= 4 && uint8_t(bytes[0]) == 0x76 && uint8_t(bytes[1]) == 0x2f &&
         uint8_t(bytes[2]) == 0x31 && uint8_t(bytes[3]) == 0x01;
}

constexpr int kMaxDim = 1 << 16;  // 65,536 pixels a side: far above anything pelt reads.

void check_dims(const fs::path& path, long long w, long long h, int channels) {
  if (w <= 0 || h <= 0) throw InputError(path.string(), "image has no pixels");
  if (w > kMaxDim || h > kMaxDim) {
    throw InputError(path.string(),
                     "image of " + std::to_string(w) + " x " + std::to_string(h) +
                         " pixels is too large (at most " + std::to_string(kMaxDim) +
                         " a side); it would need " +
                         format_bytes(checked_mul(checked_mul(size_t(w), size_t(h)), size_t(channels) * 4)));
  }
  try {
    check_allocation(checked_mul(checked_mul(size_t(w), size_t(h)), size_t(channels) * 4 * 2),
                     "decoding this image");
  } catch (const MemoryLimitError& e) {
    throw InputError(path.string(), e.what());
  }
}

uint32_t be32(const std::string& b, size_t at) {
  return uint32_t(uint8_t(b[at])) << 24 | uint32_t(uint8_t(b[at + 1])) << 16 |
         uint32_t(uint8_t(b[at + 2])) << 8 | uint32_t(uint8_t(b[at + 3]));
}

// A PNG's size from its IHDR chunk, checked before stb_image sees it: stb refuses sizes above
// 2^24 with only "too large", and the message should say what the image would need.
void check_png_header(const fs::path& path, const std::string& bytes) {
  static const char kSig[8] = {char(0x89), 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 26 || bytes.compare(0, 8, kSig, 8) != 0 || bytes.compare(12, 4, "IHDR") != 0) return;
  const uint32_t w = be32(bytes, 16), h = be32(bytes, 20);
  const uint8_t type = uint8_t(bytes[25]);
  const int channels = type == 0 ? 1 : type == 4 ? 2 : type == 6 ? 4 : 3;
  check_dims(path, w, h, channels);
}

// The data window of an EXR's (first) header, read by hand so that an absurd size is refused,
// saying what it would need, before OpenEXR allocates anything for it. nullopt when not found.
std::optional<std::pair<long long, long long>> exr_data_window(const fs::path& path, const std::string& b) {
  size_t pos = 8;  // magic and version
  for (int attr = 0; attr < 1000; ++attr) {
    const size_t name_end = b.find('\0', pos);
    if (name_end == std::string::npos || name_end == pos) return std::nullopt;  // end of the header
    const size_t type_end = b.find('\0', name_end + 1);
    if (type_end == std::string::npos || b.size() - type_end < 5) return std::nullopt;
    const uint32_t size = le_u32(b, type_end + 1);
    const size_t value = type_end + 5;
    // OpenEXR would allocate the claimed size before finding the file too short.
    if (size > b.size() - value) {
      throw InputError(path.string(), "damaged EXR header: an attribute claims " + std::to_string(size) +
                                          " bytes but only " + std::to_string(b.size() - value) + " remain");
    }
    if (b.compare(pos, name_end - pos, "dataWindow") == 0 && size == 16 &&
        b.compare(name_end + 1, type_end - name_end - 1, "box2i") == 0) {
      const long long x0 = int32_t(le_u32(b, value)), y0 = int32_t(le_u32(b, value + 4)),
                      x1 = int32_t(le_u32(b, value + 8)), y1 = int32_t(le_u32(b, value + 12));
      return std::make_pair(x1 - x0 + 1, y1 - y0 + 1);
    }
    pos = value + size;
  }
  return std::nullopt;
}

Image read_stb(const fs::path& path, const std::string& bytes, bool srgb) {
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  if (bytes.size() > size_t(INT32_MAX)) throw InputError(path.string(), "file too large to decode");
  check_png_header(path, bytes);
  const int len = int(bytes.size());
  int w = 0, h = 0, n = 0;
  if (!stbi_info_from_memory(data, len, &w, &h, &n)) {
    const char* why = stbi_failure_reason();
    throw InputError(path.string(),
                     std::string("not a readable PNG/JPEG image (") + (why ? why : "unknown") + ")");
  }
  check_dims(path, w, h, n);
  const bool is16 = stbi_is_16_bit_from_memory(data, len) != 0;
  Image img(w, h, n);
  const bool has_alpha = n == 2 || n == 4;
  auto decode = [&](auto* pixels, float scale, auto&& to_linear) {
    if (!pixels) {
      const char* why = stbi_failure_reason();
      const std::string detail = why && *why ? std::string(": stb_image says '") + why + "'" : std::string();
      throw InputError(path.string(), "cannot decode the image: its data is damaged or cut short" + detail);
    }
    const size_t count = size_t(w) * h * n;
    float* out = img.data().data();
    for (size_t i = 0; i < count; ++i) {
      const bool alpha = has_alpha && (i % n) == size_t(n - 1);
      const float v = float(pixels[i]) * scale;
      out[i] = (alpha || !srgb) ? v : to_linear(v);
    }
    stbi_image_free(pixels);
  };
  if (is16) {
    decode(stbi_load_16_from_memory(data, len, &w, &h, &n, 0), 1.0f / 65535.0f, srgb_to_linear);
  } else {
    decode(stbi_load_from_memory(data, len, &w, &h, &n, 0), 1.0f / 255.0f, srgb_to_linear);
  }
  return img;
}

// A read-only in-memory stream for OpenEXR, so the file is read once and bounded by read_file.
class MemIStream : public Imf::IStream {
 public:
  MemIStream(const fs::path& path, const std::string& bytes)
      : Imf::IStream(path.string().c_str()), bytes_(bytes) {}
  bool read(char c[], int n) override {
    if (n < 0 || pos_ + uint64_t(n) > bytes_.size()) throw Iex::InputExc("unexpected end of file");
    std::memcpy(c, bytes_.data() + pos_, size_t(n));
    pos_ += uint64_t(n);
    return pos_ < bytes_.size();
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override { pos_ = std::min<uint64_t>(pos, bytes_.size()); }
  void clear() override {}

 private:
  const std::string& bytes_;
  uint64_t pos_ = 0;
};

Image read_exr(const fs::path& path, const std::string& bytes) {
  if (const auto dw = exr_data_window(path, bytes)) check_dims(path, dw->first, dw->second, 4);
  try {
    // Multi-part files or headers the scan above missed: OpenEXR itself refuses what exceeds this.
    static const bool limited = [] {
      Imf::Header::setMaxImageSize(kMaxDim, kMaxDim);
      Imf::Header::setMaxTileSize(kMaxDim, kMaxDim);
      return true;
    }();
    (void)limited;
    MemIStream stream(path, bytes);
    Imf::InputFile file(stream);
    const Imath::Box2i dw = file.header().dataWindow();
    const long long w = (long long)dw.max.x - dw.min.x + 1, h = (long long)dw.max.y - dw.min.y + 1;
    const Imf::ChannelList& ch = file.header().channels();
    const bool has_r = ch.findChannel("R"), has_g = ch.findChannel("G"), has_b = ch.findChannel("B");
    const bool has_y = ch.findChannel("Y"), has_a = ch.findChannel("A");
    int n = 0;
    if (has_r || has_g || has_b)
      n = has_a ? 4 : 3;
    else if (has_y)
      n = has_a ? 2 : 1;
    else
      throw InputError(path.string(), "EXR has no R, G, B or Y channel");
    check_dims(path, w, h, n);
    Image img(int(w), int(h), n);
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(img.data().data());
    const size_t xs = n * sizeof(float), ys = xs * size_t(w);
    auto slice = [&](const char* name, int c, double fill) {
      // Slice::Make offsets the pointer by the data window's origin without pointer overflow.
      fb.insert(name, Imf::Slice::Make(Imf::FLOAT, base + c * sizeof(float), dw, xs, ys, 1, 1, fill));
    };
    if (n >= 3) {
      slice("R", 0, 0.0), slice("G", 1, 0.0), slice("B", 2, 0.0);
      if (has_a) slice("A", 3, 1.0);
    } else {
      slice("Y", 0, 0.0);
      if (has_a) slice("A", 1, 1.0);
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    for (float& v : img.data()) {
      if (!std::isfinite(v)) throw InputError(path.string(), "EXR holds NaN or infinite values");
    }
    return img;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path.string(), std::string("not a readable EXR image (") + e.what() + ")");
  }
}

Image read_any(const fs::path& path, bool srgb) {
  const std::string bytes = read_file(path);
  if (bytes.empty()) throw InputError(path.string(), "file is empty");
  if (is_exr_bytes(bytes)) return read_exr(path, bytes);
  if (is_hdr_bytes(bytes)) return parse_hdr(bytes, path.string());
  return read_stb(path, bytes, srgb);
}

void stb_write_cb(void* ctx, void* data, int size) {
  static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size_t(size));
}

void write_png_impl(const fs::path& path, const Image& image, bool srgb, const ImageMetadata& meta = {}) {
  if (image.empty()) throw InputError(path.string(), "cannot write an empty image");
  const int n = image.channels();
  std::vector<uint8_t> px(image.data().size());
  for (size_t i = 0; i < px.size(); ++i) {
    const bool alpha = (n == 2 || n == 4) && (i % n) == size_t(n - 1);
    const float v = image.data()[i];
    px[i] = (alpha || !srgb)
                ? uint8_t(std::lround(std::clamp(std::isfinite(v) ? v : 0.0f, 0.0f, 1.0f) * 255.0f))
                : linear_to_srgb8(v);
  }
  std::string out;
  stbi_write_png_compression_level = 6;
  if (!stbi_write_png_to_func(stb_write_cb, &out, image.width(), image.height(), n, px.data(),
                              image.width() * n)) {
    throw InputError(path.string(), "PNG encoding failed");
  }
  if (!meta.empty()) out = png_with_text(out, meta, path.string());
  write_file_atomic(path, out);
}

}  // namespace

Image read_image(const fs::path& path) {
  return read_any(path, true);
}
Image read_image_data(const fs::path& path) {
  return read_any(path, false);
}

Image decode_image(const std::string& bytes, const fs::path& name) {
  if (bytes.empty()) throw InputError(name.string(), "file is empty");
  if (is_exr_bytes(bytes)) return read_exr(name, bytes);
  if (is_hdr_bytes(bytes)) return parse_hdr(bytes, name.string());
  return read_stb(name, bytes, true);
}

void write_png(const fs::path& path, const Image& image) {
  write_png_impl(path, image, true);
}
void write_png_data(const fs::path& path, const Image& image) {
  write_png_impl(path, image, false);
}

void write_exr(const fs::path& path, const Image& image) {
  if (image.empty()) throw InputError(path.string(), "cannot write an empty image");
  const Image rgba = image.converted(4);
  AtomicOutput out(path);
  try {
    Imf::Header header(rgba.width(), rgba.height());
    for (const char* c : {"R", "G", "B", "A"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
    Imf::OutputFile file(out.temp_path().c_str(), header);
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(const_cast<float*>(rgba.data().data()));
    const size_t xs = 4 * sizeof(float), ys = xs * size_t(rgba.width());
    const char* names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
    file.setFrameBuffer(fb);
    file.writePixels(rgba.height());
  } catch (const std::exception& e) {
    throw InputError(path.string(), std::string("cannot write EXR: ") + e.what());
  }
  out.commit();
}

void write_image(const fs::path& path, const Image& image) {
  const std::string e = lower_ext(path);
  if (e == ".png") return write_png(path, image);
  if (e == ".exr") return write_exr(path, image);
  throw InputError(path.string(), "unknown output format '" + e + "' (use .png or .exr)");
}

void write_image(const fs::path& path, const Image& image, ExrPrecision precision,
                 const ImageMetadata& meta) {
  const std::string e = lower_ext(path);
  if (e == ".png") return write_png_impl(path, image, true, meta);
  if (e != ".exr") throw InputError(path.string(), "unknown output format '" + e + "' (use .png or .exr)");
  if (image.empty()) throw InputError(path.string(), "cannot write an empty image");
  const Image rgba = image.converted(4);
  write_exr_layers(path, {{&rgba, {"R", "G", "B", "A"}}}, precision, meta);
}

}  // namespace pelt
