#include <pelt/io/hdr.h>

#include <pelt/core/bytes.h>
#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/io/atomic_file.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace pelt {
namespace {

constexpr long long kMaxSide = 1 << 16;

// A cursor over the bytes with the file name for messages.
struct Reader {
  const std::string& b;
  const std::string& name;
  size_t at = 0;

  [[noreturn]] void fail(const std::string& what) const { throw InputError(name, what); }
  bool done() const { return at >= b.size(); }
  // One header line without its newline; false at the end of the data.
  bool line(std::string& out) {
    if (done()) return false;
    const size_t nl = b.find('\n', at);
    const size_t end = nl == std::string::npos ? b.size() : nl;
    if (end - at > 4096) fail("HDR header line longer than 4096 bytes");
    out.assign(b, at, end - at);
    if (!out.empty() && out.back() == '\r') out.pop_back();
    at = nl == std::string::npos ? b.size() : nl + 1;
    return true;
  }
};

void decode_pixel(const uint8_t* rgbe, float* out) {
  if (rgbe[3] == 0) {
    out[0] = out[1] = out[2] = 0.0f;
    return;
  }
  const float f = std::ldexp(1.0f, int(rgbe[3]) - 136);
  for (int c = 0; c < 3; ++c) out[c] = (float(rgbe[c]) + 0.5f) * f;
}

std::string shown(const std::string& s) {
  std::string q = s.substr(0, 60);
  for (char& c : q)
    if (uint8_t(c) < 32 || uint8_t(c) > 126) c = '?';
  return "'" + q + (s.size() > 60 ? "...'" : "'");
}

[[noreturn]] void truncated(const Reader& r, long long y, long long h) {
  r.fail("HDR pixel data ends in scanline " + std::to_string(y) + " of " + std::to_string(h) +
         " (truncated)");
}

// The header up to and including the resolution line; returns the size after the checks that
// come before any allocation (the memory ceiling, and at least 4 bytes a scanline left).
std::pair<long long, long long> read_hdr_header(Reader& r) {
  if (r.b.empty()) r.fail("file is empty");
  std::string line;
  r.line(line);
  if (line.rfind("#?RADIANCE", 0) != 0 && line.rfind("#?RGBE", 0) != 0)
    r.fail("not a Radiance HDR file (it does not start with #?RADIANCE or #?RGBE)");
  // Variables up to the blank line.
  for (;;) {
    if (!r.line(line)) r.fail("HDR header ends before its blank line and resolution");
    if (line.empty()) break;
    if (line.rfind("FORMAT=", 0) == 0 && line != "FORMAT=32-bit_rle_rgbe")
      r.fail("HDR " + shown(line) + " is not supported (only FORMAT=32-bit_rle_rgbe)");
  }
  if (!r.line(line)) r.fail("HDR header ends before the resolution line");
  long long h = 0, w = 0;
  char tail = 0;
  if (std::sscanf(line.c_str(), "-Y %lld +X %lld%c", &h, &w, &tail) != 2)
    r.fail("HDR resolution line " + shown(line) + " is not supported (expected '-Y height +X width')");
  if (w <= 0 || h <= 0) r.fail("HDR image has no pixels (" + line + ")");
  if (w > kMaxSide || h > kMaxSide)
    r.fail("HDR image of " + std::to_string(w) + " x " + std::to_string(h) +
           " pixels is too large (at most " + std::to_string(kMaxSide) + " a side)");
  try {
    check_allocation(checked_mul(checked_mul(size_t(w), size_t(h)), size_t(3 * 4 + 4)),
                     "decoding this image");
  } catch (const MemoryLimitError& e) {
    r.fail(e.what());
  }
  // Every scanline takes at least 4 bytes (a flat or repeat pixel, or the run-length header), so
  // a claim far beyond the data is refused before allocating for it.
  const size_t left = r.b.size() - r.at;
  if (left / 4 < size_t(h))
    r.fail("HDR pixel data ends before scanline " + std::to_string(left / 4) + " of " + std::to_string(h) +
           " (truncated)");
  return {w, h};
}

// A run-length scanline (its 4-byte header already checked): each channel in runs.
void read_rle_scanline(Reader& r, long long y, long long w, long long h, std::vector<uint8_t>& scan) {
  const uint8_t* p = reinterpret_cast<const uint8_t*>(r.b.data());
  const size_t n = r.b.size();
  r.at += 4;
  for (int c = 0; c < 4; ++c) {
    long long x = 0;
    while (x < w) {
      if (r.at >= n) truncated(r, y, h);
      int count = p[r.at++];
      if (count > 128) {
        count -= 128;
        if (x + count > w) r.fail("HDR scanline " + std::to_string(y) + ": a run overruns the line");
        if (r.at >= n) truncated(r, y, h);
        const uint8_t v = p[r.at++];
        for (int k = 0; k < count; ++k) scan[size_t(x++) * 4 + size_t(c)] = v;
      } else {
        if (count == 0) r.fail("HDR scanline " + std::to_string(y) + ": a run of length 0");
        if (x + count > w) r.fail("HDR scanline " + std::to_string(y) + ": a run overruns the line");
        if (r.at + size_t(count) > n) truncated(r, y, h);
        for (int k = 0; k < count; ++k) scan[size_t(x++) * 4 + size_t(c)] = p[r.at++];
      }
    }
  }
}

// Flat pixels; (1, 1, 1, k) repeats the previous pixel k << shift times (old RLE).
void read_flat_scanline(Reader& r, long long y, long long w, long long h, std::vector<uint8_t>& scan) {
  const uint8_t* p = reinterpret_cast<const uint8_t*>(r.b.data());
  const size_t n = r.b.size();
  long long x = 0;
  int shift = 0;
  while (x < w) {
    if (r.at + 4 > n) truncated(r, y, h);
    const uint8_t* px = p + r.at;
    r.at += 4;
    if (px[0] == 1 && px[1] == 1 && px[2] == 1) {
      if (x == 0) r.fail("HDR scanline " + std::to_string(y) + ": a repeat code with no pixel before it");
      if (shift > 24) r.fail("HDR scanline " + std::to_string(y) + ": a run overruns the line");
      const long long count = (long long)(px[3]) << shift;
      if (x + count > w) r.fail("HDR scanline " + std::to_string(y) + ": a run overruns the line");
      for (long long k = 0; k < count; ++k, ++x)
        std::copy_n(&scan[size_t(x - 1) * 4], 4, &scan[size_t(x) * 4]);
      shift += 8;
    } else {
      std::copy_n(px, 4, &scan[size_t(x) * 4]);
      ++x;
      shift = 0;
    }
  }
}

}  // namespace

bool is_hdr_bytes(const std::string& bytes) {
  return bytes.size() >= 2 && bytes[0] == '#' && bytes[1] == '?';
}

Image parse_hdr(const std::string& bytes, const std::string& name) {
  Reader r{bytes, name};
  const auto [w, h] = read_hdr_header(r);
  Image img(int(w), int(h), 3);
  std::vector<uint8_t> scan(size_t(w) * 4);
  const uint8_t* p = reinterpret_cast<const uint8_t*>(bytes.data());
  for (long long y = 0; y < h; ++y) {
    if (r.at + 4 > bytes.size()) truncated(r, y, h);
    const uint8_t* q = p + r.at;
    const bool rle = w >= 8 && w < 32768 && q[0] == 2 && q[1] == 2 && (q[2] & 0x80) == 0;
    if (rle) {
      const long long sw = (static_cast<long long>(q[2]) << 8) | q[3];
      if (sw != w)
        r.fail("HDR scanline " + std::to_string(y) + " says it is " + std::to_string(sw) +
               " pixels wide, the image is " + std::to_string(w));
      read_rle_scanline(r, y, w, h, scan);
    } else {
      read_flat_scanline(r, y, w, h, scan);
    }
    for (long long x = 0; x < w; ++x) decode_pixel(&scan[size_t(x) * 4], img.pixel(int(x), int(y)));
  }
  return img;
}

std::string encode_hdr(const Image& image) {
  PELT_CHECK(!image.empty()) << "encoding an empty image";
  const int w = image.width(), h = image.height(), nc = image.channels();
  std::string out =
      "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " + std::to_string(h) + " +X " + std::to_string(w) + "\n";
  std::vector<uint8_t> scan(size_t(w) * 4);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float* s = image.pixel(x, y);
      float rgb[3];
      for (int c = 0; c < 3; ++c) {
        const float v = nc >= 3 ? s[c] : s[0];
        rgb[c] = std::isfinite(v) && v > 0 ? v : 0.0f;
      }
      uint8_t* e = &scan[size_t(x) * 4];
      const float m = std::max({rgb[0], rgb[1], rgb[2]});
      int ex = 0;
      std::frexp(m, &ex);  // m = f · 2^ex, f in [0.5, 1): mantissas m · 2^(8 − ex) < 256
      if (m < 1e-32f || ex + 128 < 1) {
        e[0] = e[1] = e[2] = e[3] = 0;
        continue;
      }
      if (ex > 127) {  // beyond RGBE's range: the largest exponent, the colour's proportions kept
        for (int c = 0; c < 3; ++c) e[c] = uint8_t(std::min(255.0f, rgb[c] / m * 255.0f));
        e[3] = 255;
        continue;
      }
      for (int c = 0; c < 3; ++c) e[c] = uint8_t(std::min(255.0f, std::ldexp(rgb[c], 8 - ex)));
      e[3] = uint8_t(ex + 128);
    }
    if (w < 8 || w > 32767) {
      out.append(reinterpret_cast<const char*>(scan.data()), scan.size());
      continue;
    }
    out += char(2), out += char(2), out += char(w >> 8), out += char(w & 255);
    for (int c = 0; c < 4; ++c) {
      int x = 0;
      while (x < w) {
        // A run of at least 3 equal bytes is written as a run; the rest as literals.
        int run = 1;
        while (x + run < w && run < 127 && scan[size_t(x + run) * 4 + c] == scan[size_t(x) * 4 + c]) ++run;
        if (run >= 3) {
          out += char(128 + run), out += char(scan[size_t(x) * 4 + c]);
          x += run;
          continue;
        }
        int lit = 0;
        while (x + lit < w && lit < 128) {
          int r2 = 1;
          while (x + lit + r2 < w && r2 < 3 &&
                 scan[size_t(x + lit + r2) * 4 + c] == scan[size_t(x + lit) * 4 + c])
            ++r2;
          if (r2 >= 3) break;
          ++lit;
        }
        out += char(lit);
        for (int k = 0; k < lit; ++k) out += char(scan[size_t(x + k) * 4 + c]);
        x += lit;
      }
    }
  }
  return out;
}

void write_hdr(const std::filesystem::path& path, const Image& image) {
  if (image.empty()) throw InputError(path.string(), "cannot write an empty image");
  write_file_atomic(path, encode_hdr(image));
}

}  // namespace pelt
