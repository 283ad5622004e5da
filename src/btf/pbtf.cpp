#include <pelt/btf/pbtf.h>

#include <pelt/core/bytes.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/text.h>
#include <pelt/io/atomic_file.h>

#include <Imath/half.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace pelt {
namespace {

constexpr unsigned char kMagic[8] = {0x89, 'P', 'B', 'T', 'F', '\r', '\n', 0x1a};
constexpr uint32_t kFlagFloat32 = 1u;

void put_u32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& s, uint64_t v) {
  for (int i = 0; i < 8; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}
void put_f32(std::string& s, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  put_u32(s, v);
}
void set_u32(std::string& s, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + i] = char((v >> (8 * i)) & 0xff);
}

std::string hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

}  // namespace

uint32_t crc32_of(const void* data, size_t size, uint32_t crc) {
  const auto* p = static_cast<const Bytef*>(data);
  uLong c = crc;
  while (size > 0) {
    const uInt n = uInt(std::min<size_t>(size, 1u << 30));
    c = ::crc32(c, p, n);
    p += n, size -= n;
  }
  return uint32_t(c);
}

uint16_t float_to_half(float f) {
  // Imath rounds to nearest even and keeps a NaN a NaN (its payload's top bits, not one fixed NaN).
  return Imath::half(f).bits();
}

float half_to_float(uint16_t h) {
  Imath::half v;
  v.setBits(h);
  return float(v);
}

std::string encode_pbtf(const LowPassBtf& btf, PbtfPrecision precision, const std::string& name) {
  PELT_CHECK(!btf.empty()) << "encoding an empty BTF";
  PELT_CHECK(btf.description.size() <= kPbtfMaxDescription)
      << "description of " << btf.description.size() << " bytes";
  const bool f32 = precision == PbtfPrecision::Float;
  const size_t values = btf.data().size();
  const size_t data_bytes = values * (f32 ? 4 : 2);
  std::string s;
  s.reserve(kPbtfHeaderBytes + 8 * size_t(btf.view_count() + btf.light_count()) + btf.description.size() +
            data_bytes);
  s.append(reinterpret_cast<const char*>(kMagic), 8);
  put_u32(s, kPbtfVersion);
  put_u32(s, uint32_t(kPbtfHeaderBytes));
  put_u32(s, f32 ? kFlagFloat32 : 0u);
  put_u32(s, uint32_t(btf.view_count()));
  put_u32(s, uint32_t(btf.light_count()));
  put_u32(s, uint32_t(btf.k()));
  put_u32(s, 3u);
  put_u32(s, uint32_t(btf.description.size()));
  put_u64(s, data_bytes);
  put_u32(s, 0);  // payload CRC, filled below
  put_u32(s, 0);
  put_u32(s, 0);
  put_u32(s, 0);  // header CRC, filled below
  PELT_CHECK(s.size() == kPbtfHeaderBytes);
  for (const auto* table : {&btf.views(), &btf.lights()}) {
    for (const HemiDirection& d : *table) put_f32(s, d.theta_deg), put_f32(s, d.phi_deg);
  }
  s += btf.description;
  for (size_t i = 0; i < values; ++i) {
    const float v = btf.data()[i];
    if (!std::isfinite(v)) throw InputError(name, "BTF value " + std::to_string(i) + " is not finite");
    if (f32) {
      put_f32(s, v);
    } else {
      if (std::abs(v) > 65504.0f) {
        throw InputError(name, "BTF value " + compact_number(v) +
                                   " exceeds the float16 range (65504); use float32 precision");
      }
      const uint16_t h = float_to_half(v);
      s.push_back(char(h & 0xff));
      s.push_back(char(h >> 8));
    }
  }
  set_u32(s, 48, crc32_of(s.data() + kPbtfHeaderBytes, s.size() - kPbtfHeaderBytes));
  set_u32(s, 60, crc32_of(s.data(), 60));
  return s;
}

namespace {

// The header's fields once its magic, version, checksum, sizes and counts are checked.
struct DecodedHeader {
  uint32_t version = 0, nv = 0, nl = 0, k = 0, desc_bytes = 0;
  bool f32 = false;
  size_t values = 0;       // K * K * views * lights * 3
  size_t expect_data = 0;  // the table's bytes
};

// Magic, version and the header's checksum, before any field is trusted.
uint32_t check_header_frame(const std::string& s, const std::string& name) {
  if (s.size() < 8 || std::memcmp(s.data(), kMagic, 8) != 0) {
    throw InputError(name, "not a .pbtf file (wrong magic bytes" +
                               std::string(s.size() < 8 ? ", file too short" : "") + ")");
  }
  if (s.size() < kPbtfHeaderBytes) {
    throw InputError(name, "truncated: " + std::to_string(s.size()) + " bytes, shorter than the " +
                               std::to_string(kPbtfHeaderBytes) + "-byte header");
  }
  const uint32_t version = le_u32(s, 8);
  if (version != kPbtfVersion) {
    throw InputError(name, "unsupported .pbtf version " + std::to_string(version) +
                               " (this pelt reads version " + std::to_string(kPbtfVersion) + ")");
  }
  const uint32_t header_crc = le_u32(s, 60), header_crc_now = crc32_of(s.data(), 60);
  if (header_crc != header_crc_now) {
    throw InputError(name, "header checksum mismatch (stored " + hex(header_crc) + ", computed " +
                               hex(header_crc_now) + "): the file is damaged");
  }
  return version;
}

DecodedHeader read_header(const std::string& s, const std::string& name) {
  DecodedHeader h;
  h.version = check_header_frame(s, name);
  const uint32_t header_bytes = le_u32(s, 12), flags = le_u32(s, 16);
  h.nv = le_u32(s, 20), h.nl = le_u32(s, 24), h.k = le_u32(s, 28);
  const uint32_t channels = le_u32(s, 32);
  h.desc_bytes = le_u32(s, 36);
  const uint64_t data_bytes = le_u64(s, 40);
  if (header_bytes != kPbtfHeaderBytes)
    throw InputError(name, "header size " + std::to_string(header_bytes) + " is not 64");
  if (flags & ~kFlagFloat32) throw InputError(name, "unknown flags " + hex(flags));
  if (le_u32(s, 52) != 0 || le_u32(s, 56) != 0) throw InputError(name, "reserved header fields are not zero");
  if (channels != 3) throw InputError(name, std::to_string(channels) + " channels (expected 3, RGB)");
  auto count = [&](uint32_t v, uint32_t max, const char* what) {
    if (v < 1 || v > max) {
      throw InputError(name, std::string("absurd ") + what + " " + std::to_string(v) + " (expected 1 to " +
                                 std::to_string(max) + ")");
    }
  };
  count(h.nv, kPbtfMaxDirections, "view count");
  count(h.nl, kPbtfMaxDirections, "light count");
  count(h.k, kPbtfMaxK, "texel grid size K");
  if (h.desc_bytes > kPbtfMaxDescription)
    throw InputError(name, "absurd description length " + std::to_string(h.desc_bytes));
  h.f32 = (flags & kFlagFloat32) != 0;
  h.values = checked_mul(checked_mul(checked_mul(size_t(h.k), size_t(h.k)), checked_mul(h.nv, h.nl)), 3);
  h.expect_data = checked_mul(h.values, h.f32 ? 4 : 2);
  if (data_bytes != h.expect_data) {
    throw InputError(name, "data size " + std::to_string(data_bytes) + " does not match " +
                               std::to_string(h.nv) + " views x " + std::to_string(h.nl) + " lights x " +
                               std::to_string(h.k) + "^2 texels x RGB (" + std::to_string(h.expect_data) +
                               " bytes)");
  }
  return h;
}

// The file's length against the header, the table's allocation and the payload's checksum.
void check_payload(const std::string& s, const DecodedHeader& h, const std::string& name) {
  const size_t tables = 8 * size_t(h.nv + h.nl);
  const size_t total = kPbtfHeaderBytes + tables + h.desc_bytes + h.expect_data;
  if (s.size() < total) {
    throw InputError(name, "truncated: " + std::to_string(s.size()) + " bytes, the header promises " +
                               std::to_string(total));
  }
  if (s.size() > total)
    throw InputError(name, std::to_string(s.size() - total) + " unexpected bytes after the data");
  try {
    check_allocation(checked_mul(h.values, sizeof(float)), "the BTF table");
  } catch (const MemoryLimitError& e) {
    throw InputError(name, e.what());
  }
  const uint32_t crc = le_u32(s, 48),
                 crc_now = crc32_of(s.data() + kPbtfHeaderBytes, s.size() - kPbtfHeaderBytes);
  if (crc != crc_now) {
    throw InputError(name, "data checksum mismatch (stored " + hex(crc) + ", computed " + hex(crc_now) +
                               "): the file is damaged");
  }
}

// `n` directions from byte `at` on (advanced past them): each in range, no two the same.
// `top`: the largest theta allowed (views 90, lights LowPassBtf::kMaxLightThetaDeg: sets may sample
// light below the horizon).
std::vector<HemiDirection> read_directions(const std::string& s, size_t& at, uint32_t n, const char* what,
                                           float top, const std::string& name) {
  std::vector<HemiDirection> d(n);
  for (uint32_t i = 0; i < n; ++i, at += 8) {
    d[i].theta_deg = le_f32(s, at), d[i].phi_deg = le_f32(s, at + 4);
    if (!(d[i].theta_deg >= 0 && d[i].theta_deg <= top) || !(d[i].phi_deg >= 0 && d[i].phi_deg < 360)) {
      throw InputError(name, std::string(what) + " direction " + std::to_string(i) + " (theta " +
                                 compact_number(d[i].theta_deg) + ", phi " + compact_number(d[i].phi_deg) +
                                 ") is outside theta in [0, " + compact_number(top) + "], phi in [0, 360)");
    }
  }
  for (uint32_t i = 0; i < n; ++i) {
    for (uint32_t j = i + 1; j < n; ++j) {
      if (angle_between(d[i].vector(), d[j].vector()) < 1e-4f) {
        throw InputError(name, std::string(what) + " directions " + std::to_string(i) + " and " +
                                   std::to_string(j) + " are the same direction");
      }
    }
  }
  return d;
}

// The table's values from byte `at` on, float16 or float32, each finite.
void read_values(const std::string& s, size_t at, const DecodedHeader& h, float* out,
                 const std::string& name) {
  for (size_t i = 0; i < h.values; ++i) {
    float v;
    if (h.f32) {
      v = le_f32(s, at), at += 4;
    } else {
      v = half_to_float(uint16_t(uint8_t(s[at]) | (uint16_t(uint8_t(s[at + 1])) << 8))), at += 2;
    }
    if (!std::isfinite(v))
      throw InputError(name, "value " + std::to_string(i) + " of the table is not finite");
    out[i] = v;
  }
}

}  // namespace

LowPassBtf decode_pbtf(const std::string& s, const std::string& name, PbtfInfo* info) {
  const DecodedHeader h = read_header(s, name);
  check_payload(s, h, name);
  size_t at = kPbtfHeaderBytes;
  std::vector<HemiDirection> views = read_directions(s, at, h.nv, "view", 90.0f, name);
  std::vector<HemiDirection> lights =
      read_directions(s, at, h.nl, "light", LowPassBtf::kMaxLightThetaDeg, name);
  LowPassBtf btf(std::move(views), std::move(lights), int(h.k));
  btf.description = s.substr(at, h.desc_bytes);
  at += h.desc_bytes;
  read_values(s, at, h, btf.data().data(), name);
  if (info) {
    info->version = h.version;
    info->precision = h.f32 ? PbtfPrecision::Float : PbtfPrecision::Half;
    info->file_bytes = s.size();
    info->data_bytes = h.expect_data;
  }
  return btf;
}

void write_pbtf(const std::filesystem::path& path, const LowPassBtf& btf, PbtfPrecision precision) {
  write_file_atomic(path, encode_pbtf(btf, precision, path.string()));
}

LowPassBtf read_pbtf(const std::filesystem::path& path, PbtfInfo* info) {
  return decode_pbtf(read_file(path), path.string(), info);
}

}  // namespace pelt
