#include <pelt/io/image_layers.h>

#include <pelt/core/error.h>
#include <pelt/io/atomic_file.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>

#include <Imath/half.h>

#include <array>
#include <cstdint>

namespace fs = std::filesystem;

namespace pelt {
namespace {

uint32_t crc32(const std::string& bytes, size_t begin, size_t end) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = begin; i < end; ++i) c = table[(c ^ uint8_t(bytes[i])) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put_u32(std::string& s, uint32_t v) {
  for (int sh = 24; sh >= 0; sh -= 8) s.push_back(char((v >> sh) & 0xFF));
}
uint32_t get_u32(const std::string& s, size_t at) {
  return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 |
         uint32_t(uint8_t(s[at + 2])) << 8 | uint32_t(uint8_t(s[at + 3]));
}

bool ascii(const std::string& s) {
  for (char c : s)
    if (uint8_t(c) >= 0x80 || c == 0) return false;
  return true;
}

std::string chunk(const std::string& type, const std::string& data) {
  std::string c;
  put_u32(c, uint32_t(data.size()));
  c += type + data;
  put_u32(c, crc32(c, 4, c.size()));
  return c;
}

constexpr size_t kSignature = 8;

}  // namespace

std::string png_with_text(const std::string& png, const ImageMetadata& metadata, const std::string& name) {
  if (png.size() < kSignature + 12 || png.compare(kSignature + 4, 4, "IHDR") != 0)
    throw InputError(name, "not PNG bytes");
  const size_t after_ihdr = kSignature + 12 + get_u32(png, kSignature);
  std::string chunks;
  for (const auto& [key, value] : metadata) {
    bool key_ok = !key.empty() && key.size() <= 79;
    for (char c : key) key_ok = key_ok && c >= 0x20 && c < 0x7f;
    if (!key_ok) throw InputError(name, "bad PNG text key '" + key + "'");
    if (ascii(value))
      chunks += chunk("tEXt", key + '\0' + value);
    else  // iTXt: key, no compression, no language, no translated key, UTF-8 text
      chunks += chunk("iTXt", key + std::string("\0\0\0\0\0", 5) + value);
  }
  return png.substr(0, after_ihdr) + chunks + png.substr(after_ihdr);
}

ImageMetadata read_png_text(const fs::path& path) {
  const std::string png = read_file(path);
  if (png.size() < kSignature || png.compare(1, 3, "PNG") != 0)
    throw InputError(path.string(), "not a PNG file");
  ImageMetadata out;
  size_t at = kSignature;
  while (at + 12 <= png.size()) {
    const size_t len = get_u32(png, at);
    if (len > png.size() - at - 12)
      throw InputError(path.string(), "PNG chunk runs past the end of the file");
    const std::string type = png.substr(at + 4, 4), data = png.substr(at + 8, len);
    const size_t nul = data.find('\0');
    if (type == "tEXt" && nul != std::string::npos) {
      out.emplace_back(data.substr(0, nul), data.substr(nul + 1));
    } else if (type == "iTXt" && nul != std::string::npos && nul + 2 < data.size() && data[nul + 1] == 0) {
      const size_t lang = data.find('\0', nul + 3), tkey = data.find('\0', lang + 1);
      if (lang != std::string::npos && tkey != std::string::npos)
        out.emplace_back(data.substr(0, nul), data.substr(tkey + 1));
    }
    if (type == "IEND") break;
    at += 12 + len;
  }
  return out;
}

void write_exr_layers(const fs::path& path, const std::vector<ExrLayer>& layers, ExrPrecision precision,
                      const ImageMetadata& metadata) {
  if (layers.empty() || !layers[0].image || layers[0].image->empty())
    throw InputError(path.string(), "cannot write an empty image");
  const int w = layers[0].image->width(), h = layers[0].image->height();
  AtomicOutput out(path);
  try {
    Imf::Header header(w, h);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const auto& [key, value] : metadata) header.insert(key, Imf::StringAttribute(value));
    Imf::FrameBuffer fb;
    // OpenEXR writes a slice only into a channel of its own type: half channels from half copies.
    std::vector<std::vector<Imath::half>> halves;
    for (const ExrLayer& l : layers) {
      PELT_CHECK(l.image && l.image->width() == w && l.image->height() == h &&
                 int(l.channels.size()) == l.image->channels());
      const int n = l.image->channels();
      const float* px = l.image->data().data();
      const bool half_out = precision == ExrPrecision::Half && !l.always_float;
      for (int c = 0; c < n; ++c) {
        const std::string& name = l.channels[size_t(c)];
        header.channels().insert(name, Imf::Channel(half_out ? Imf::HALF : Imf::FLOAT));
        if (half_out) {
          std::vector<Imath::half>& hb = halves.emplace_back(size_t(w) * size_t(h));
          for (size_t i = 0; i < hb.size(); ++i) hb[i] = Imath::half(px[i * size_t(n) + size_t(c)]);
          fb.insert(name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(hb.data()), sizeof(Imath::half),
                                     sizeof(Imath::half) * size_t(w)));
        } else {
          char* base = reinterpret_cast<char*>(const_cast<float*>(px + c));
          fb.insert(name, Imf::Slice(Imf::FLOAT, base, size_t(n) * sizeof(float),
                                     size_t(n) * sizeof(float) * size_t(w)));
        }
      }
    }
    Imf::OutputFile file(out.temp_path().c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(h);
  } catch (const std::exception& e) {
    throw InputError(path.string(), std::string("cannot write EXR: ") + e.what());
  }
  out.commit();
}

namespace {
template <class Fn>
auto with_exr(const fs::path& path, Fn fn) {
  require_regular_file(path);
  try {
    Imf::InputFile file(path.c_str());
    return fn(file);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path.string(), std::string("not a readable EXR image (") + e.what() + ")");
  }
}
}  // namespace

std::vector<std::string> read_exr_channel_names(const fs::path& path) {
  return with_exr(path, [](Imf::InputFile& f) {
    std::vector<std::string> names;
    for (auto it = f.header().channels().begin(); it != f.header().channels().end(); ++it)
      names.push_back(it.name());
    return names;
  });
}

bool exr_channel_is_half(const fs::path& path, const std::string& channel) {
  return with_exr(path, [&](Imf::InputFile& f) {
    const Imf::Channel* c = f.header().channels().findChannel(channel);
    if (!c) throw InputError(path.string(), "EXR has no channel '" + channel + "'");
    return c->type == Imf::HALF;
  });
}

Image read_exr_channel(const fs::path& path, const std::string& channel) {
  return with_exr(path, [&](Imf::InputFile& f) {
    if (!f.header().channels().findChannel(channel))
      throw InputError(path.string(), "EXR has no channel '" + channel + "'");
    const Imath::Box2i dw = f.header().dataWindow();
    Image img(dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1, 1);
    Imf::FrameBuffer fb;
    fb.insert(channel, Imf::Slice::Make(Imf::FLOAT, img.data().data(), dw, sizeof(float),
                                        sizeof(float) * size_t(img.width())));
    f.setFrameBuffer(fb);
    f.readPixels(dw.min.y, dw.max.y);
    return img;
  });
}

ImageMetadata read_exr_metadata(const fs::path& path) {
  return with_exr(path, [](Imf::InputFile& f) {
    ImageMetadata out;
    for (auto it = f.header().begin(); it != f.header().end(); ++it)
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        out.emplace_back(it.name(), s->value());
    return out;
  });
}

}  // namespace pelt
