#include <pelt/btf/import.h>

#include <pelt/btf/lowpass.h>
#include <pelt/btf/pbtf.h>
#include <pelt/btf/zip.h>
#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/core/progress.h>
#include <pelt/core/text.h>
#include <pelt/io/image_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <mutex>

namespace fs = std::filesystem;

namespace pelt {
namespace {

std::string lower(std::string_view s) {
  std::string r(s);
  std::transform(r.begin(), r.end(), r.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return r;
}

bool is_image_ext(const std::string& ext) {
  const std::string e = lower(ext);
  return e == ".jpg" || e == ".jpeg" || e == ".png" || e == ".exr";
}

// "015" -> 15; "7.5" -> 7.5. At most 8 characters, digits with an optional fraction.
bool parse_angle(std::string_view s, size_t& at, float& out) {
  const size_t start = at;
  while (at < s.size() && std::isdigit(uint8_t(s[at]))) ++at;
  if (at == start) return false;
  if (at < s.size() && s[at] == '.') {
    ++at;
    const size_t frac = at;
    while (at < s.size() && std::isdigit(uint8_t(s[at]))) ++at;
    if (at == frac) return false;
  }
  if (at - start > 8) return false;
  out = std::stof(std::string(s.substr(start, at - start)));
  return true;
}

// "tv030_pv060" (a UTIA view folder) -> the view; nullopt when the name is something else.
std::optional<HemiDirection> parse_view_folder(std::string_view name) {
  const std::string s = lower(name);
  size_t at = 0;
  HemiDirection d;
  if (s.compare(0, 2, "tv") != 0) return std::nullopt;
  at = 2;
  if (!parse_angle(s, at, d.theta_deg)) return std::nullopt;
  if (at >= s.size() || (s[at] != '_' && s[at] != ' ')) return std::nullopt;
  ++at;
  if (s.compare(at, 2, "pv") != 0) return std::nullopt;
  at += 2;
  if (!parse_angle(s, at, d.phi_deg) || at != s.size()) return std::nullopt;
  return d;
}

std::string angle_text(float a) {
  char buf[32];
  if (a == std::floor(a) && a < 1000)
    std::snprintf(buf, sizeof buf, "%03d", int(a));
  else
    std::snprintf(buf, sizeof buf, "%g", double(a));
  return buf;
}

std::string dir_text(const HemiDirection& d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(theta %g, phi %g)", double(d.theta_deg), double(d.phi_deg));
  return buf;
}

struct Item {
  std::string display;   // for messages: the path, or ARCHIVE:ENTRY
  fs::path file;         // folder sets
  size_t zip_index = 0;  // zip sets
  uint64_t bytes = 0;
  BtfImageName name;
  bool in_view_folder = false;
};

// The images of a set as they are listed: each candidate file is kept when it is an image with a
// BTF name (and, inside a UTIA view folder, the folder's view), counted as ignored when it is not
// an image, and refused when it is an image with a bad name.
struct ImageList {
  std::vector<Item> items;
  size_t ignored = 0;

  void add(Item it, const std::string& base, const std::string& parent) {
    const fs::path bp(base);
    if (!is_image_ext(bp.extension().string())) {
      ++ignored;
      return;
    }
    std::string why;
    const auto n = parse_btf_image_name(bp.stem().string(), &why);
    if (!n) {
      throw InputError(
          it.display,
          "not a BTF image name: " + why +
              " (expected 'tl{theta} pl{phi} tv{theta} pv{phi}', e.g. 'tl015 pl000 tv030 pv060.jpg')");
    }
    it.name = *n;
    if (const auto folder = parse_view_folder(parent)) {
      if (folder->theta_deg != n->view.theta_deg || folder->phi_deg != n->view.phi_deg) {
        throw InputError(it.display, "lies in the folder of view " + dir_text(*folder) +
                                         " but its name says view " + dir_text(n->view));
      }
      it.in_view_folder = true;
    }
    items.push_back(std::move(it));
  }
};

// The entries of a zip archive, in the archive's order (folders, dot files and __MACOSX skipped).
void list_zip(const ZipReader& zip, const std::string& src, ImageList& list) {
  const auto& entries = zip.entries();
  for (size_t i = 0; i < entries.size(); ++i) {
    const ZipEntry& e = entries[i];
    if (e.is_directory() || e.name.rfind("__MACOSX/", 0) == 0) continue;
    const size_t slash = e.name.rfind('/');
    const std::string base = slash == std::string::npos ? e.name : e.name.substr(slash + 1);
    if (base.empty() || base[0] == '.') continue;
    std::string parent;
    if (slash != std::string::npos) {
      const size_t s2 = slash == 0 ? std::string::npos : e.name.rfind('/', slash - 1);
      parent =
          e.name.substr(s2 == std::string::npos ? 0 : s2 + 1, slash - (s2 == std::string::npos ? 0 : s2 + 1));
    }
    Item it;
    it.display = src + ":" + printable(e.name);
    it.zip_index = i;
    it.bytes = e.compressed_size;
    list.add(std::move(it), base, parent);
  }
}

// The files of a folder and its subfolders (two levels at most), sorted by path.
void list_folder(const fs::path& source, ImageList& list) {
  try {
    std::vector<fs::path> files;
    for (auto it = fs::recursive_directory_iterator(source); it != fs::recursive_directory_iterator(); ++it) {
      const std::string base = it->path().filename().string();
      if (base.empty() || base[0] == '.' || base == "__MACOSX") {
        if (it->is_directory()) it.disable_recursion_pending();
        continue;
      }
      if (it->is_directory()) {
        if (it.depth() >= 2) it.disable_recursion_pending();
        continue;
      }
      if (it->is_regular_file()) files.push_back(it->path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      Item it;
      it.display = f.string();
      it.file = f;
      it.bytes = fs::file_size(f);
      list.add(std::move(it), f.filename().string(),
               f.parent_path() == source ? std::string() : f.parent_path().filename().string());
    }
  } catch (const fs::filesystem_error& e) {
    throw InputError(source.string(), std::string("cannot list the folder: ") + e.code().message());
  }
}

// The view (or light) direction table the image names give, sorted by (theta, phi); refuses more
// directions than a BTF holds and two names for one direction.
std::vector<HemiDirection> direction_table(const std::vector<Item>& items, bool light,
                                           const std::string& src) {
  std::map<std::pair<float, float>, size_t> first;  // direction -> an item that has it
  for (size_t i = 0; i < items.size(); ++i) {
    const HemiDirection& d = light ? items[i].name.light : items[i].name.view;
    first.emplace(std::make_pair(d.theta_deg, d.phi_deg), i);
  }
  std::vector<HemiDirection> dirs;
  std::vector<size_t> example;
  for (const auto& [k, i] : first) dirs.push_back({k.first, k.second}), example.push_back(i);
  if (dirs.size() > kPbtfMaxDirections) {
    throw InputError(src, "the image names give " + std::to_string(dirs.size()) + " different " +
                              (light ? "light" : "view") + " directions, more than the " +
                              std::to_string(kPbtfMaxDirections) + " a BTF can hold");
  }
  for (size_t a = 0; a < dirs.size(); ++a) {
    for (size_t b = a + 1; b < dirs.size(); ++b) {
      if (angle_between(dirs[a].vector(), dirs[b].vector()) < 1e-4f) {
        throw InputError(src, std::string(light ? "light" : "view") + " directions " + dir_text(dirs[a]) +
                                  " and " + dir_text(dirs[b]) + " are the same direction ('" +
                                  items[example[a]].display + "' and '" + items[example[b]].display + "')");
      }
    }
  }
  return dirs;
}

size_t index_of(const std::vector<HemiDirection>& t, const HemiDirection& d) {
  const auto it = std::lower_bound(t.begin(), t.end(), d, [](const HemiDirection& a, const HemiDirection& b) {
    return a.theta_deg < b.theta_deg || (a.theta_deg == b.theta_deg && a.phi_deg < b.phi_deg);
  });
  return size_t(it - t.begin());
}

// The set as a grid of view x light slots, each the index of its item.
struct ImageGrid {
  std::vector<HemiDirection> views, lights;
  std::vector<size_t> slot;  // [view * lights + light] -> item index
  bool utia = false;         // some image lies in a UTIA view folder
};

// The message for an incomplete grid: the count and the first few missing names, spelt like the
// set's first image.
[[noreturn]] void throw_incomplete(const std::vector<Item>& items, const ImageGrid& grid,
                                   const std::vector<size_t>& missing, const std::string& src) {
  const size_t nv = grid.views.size(), nl = grid.lights.size();
  const Item& ref = items.front();
  const std::string base = fs::path(ref.display).filename().string();
  const bool underscore = base.size() > 5 && base[5] == '_';
  const std::string sep = underscore ? "_" : " ";
  const std::string ext = fs::path(base).extension().string();
  std::string list;
  for (size_t m = 0; m < missing.size() && m < 4; ++m) {
    const HemiDirection& v = grid.views[missing[m] / nl];
    const HemiDirection& l = grid.lights[missing[m] % nl];
    std::string name = "tl" + angle_text(l.theta_deg) + sep + "pl" + angle_text(l.phi_deg) + sep + "tv" +
                       angle_text(v.theta_deg) + sep + "pv" + angle_text(v.phi_deg) + ext;
    if (ref.in_view_folder)
      name = "tv" + angle_text(v.theta_deg) + "_pv" + angle_text(v.phi_deg) + "/" + name;
    list += (m ? ", '" : "'") + name + "'";
  }
  if (missing.size() > 4) list += ", ...";
  throw InputError(src, "incomplete set: " + std::to_string(missing.size()) + " of the " +
                            std::to_string(nl) + " lights x " + std::to_string(nv) +
                            " views = " + std::to_string(nl * nv) + " images are missing: " + list);
}

// Places every item in its slot; refuses two images for one slot and an incomplete grid (every
// light with every view).
ImageGrid image_grid(const std::vector<Item>& items, const std::string& src) {
  ImageGrid grid;
  grid.views = direction_table(items, false, src);
  grid.lights = direction_table(items, true, src);
  const size_t nv = grid.views.size(), nl = grid.lights.size();
  check_allocation(checked_mul(checked_mul(nv, nl), sizeof(long)), "the BTF set's image grid");
  std::vector<long> slot(nv * nl, -1);
  for (size_t i = 0; i < items.size(); ++i) {
    const size_t s =
        index_of(grid.views, items[i].name.view) * nl + index_of(grid.lights, items[i].name.light);
    if (slot[s] >= 0) {
      throw InputError(src, "two images for light " + dir_text(items[i].name.light) + " and view " +
                                dir_text(items[i].name.view) + ": '" + items[size_t(slot[s])].display +
                                "' and '" + items[i].display + "'");
    }
    slot[s] = long(i);
    grid.utia = grid.utia || items[i].in_view_folder;
  }
  std::vector<size_t> missing;
  for (size_t s = 0; s < slot.size(); ++s) {
    if (slot[s] < 0) missing.push_back(s);
  }
  if (!missing.empty()) throw_incomplete(items, grid, missing, src);
  grid.slot.assign(slot.begin(), slot.end());
  return grid;
}

// Reads every image of the grid and low-passes it into a K x K BTF. The first image fixes the
// texel grid; the others are read in parallel, and of several failures the lowest slot's is
// reported, as a sequential read would.
struct GridReader {
  const std::vector<Item>& items;
  const ImageGrid& grid;
  const ZipReader* zip;  // null for folder sets
  int k;
  std::string src;
  int width = 0, height = 0;

  Image load(const Item& it) const {
    if (zip) return decode_image(zip->read(zip->entries()[it.zip_index]), it.display);
    return read_image(it.file);
  }

  void store(LowPassBtf& btf, size_t s, const Image& img) const {
    const std::vector<Vec3> t = lowpass_image(img, k);
    const size_t nl = grid.lights.size();
    const int v = int(s / nl), l = int(s % nl);
    for (int j = 0; j < k; ++j) {
      for (int i = 0; i < k; ++i) btf.set_sample(i, j, v, l, t[size_t(j) * k + i]);
    }
  }

  void read_matching(LowPassBtf& btf, const Item& first, size_t s) const {
    const Item& it = items[grid.slot[s]];
    const Image img = load(it);
    if (img.width() != width || img.height() != height) {
      throw InputError(it.display, "is " + std::to_string(img.width()) + " x " +
                                       std::to_string(img.height()) + " pixels, but '" + first.display +
                                       "' is " + std::to_string(width) + " x " + std::to_string(height) +
                                       ": the images' texel grids must agree");
    }
    store(btf, s, img);
  }

  LowPassBtf read() {
    const std::vector<size_t>& slot = grid.slot;
    const Item& first = items[slot[0]];
    const Image img0 = load(first);
    width = img0.width(), height = img0.height();
    if (k > width || k > height) {
      throw InputError(src, "low-pass size K = " + std::to_string(k) + " exceeds the images' " +
                                std::to_string(width) + " x " + std::to_string(height) + " texels");
    }
    LowPassBtf btf(grid.views, grid.lights, k);
    Progress progress("importing " + std::to_string(slot.size()) + " BTF images", slot.size());
    store(btf, 0, img0);
    progress.advance();
    std::mutex mutex;
    size_t error_at = slot.size();
    std::exception_ptr error;
    parallel_for(slot.size() - 1, 1, [&](size_t b, size_t e) {
      for (size_t q = b; q < e; ++q) {
        const size_t s = q + 1;
        {
          std::lock_guard lock(mutex);
          if (s > error_at) return;  // a lower image already failed: report that one
        }
        try {
          read_matching(btf, first, s);
        } catch (...) {
          std::lock_guard lock(mutex);
          if (s < error_at) error_at = s, error = std::current_exception();
        }
        progress.advance();
      }
    });
    if (error) std::rethrow_exception(error);
    progress.finish();
    return btf;
  }
};

}  // namespace

std::optional<BtfImageName> parse_btf_image_name(std::string_view stem, std::string* why) {
  const std::string s = lower(stem);
  BtfImageName n;
  float* fields[4] = {&n.light.theta_deg, &n.light.phi_deg, &n.view.theta_deg, &n.view.phi_deg};
  const char* tags[4] = {"tl", "pl", "tv", "pv"};
  size_t at = 0;
  auto fail = [&](const std::string& w) -> std::optional<BtfImageName> {
    if (why) *why = w;
    return std::nullopt;
  };
  for (int f = 0; f < 4; ++f) {
    if (f > 0) {
      if (at >= s.size() || (s[at] != ' ' && s[at] != '_')) {
        return fail(std::string("expected a space or '_' before '") + tags[f] + "'");
      }
      while (at < s.size() && (s[at] == ' ' || s[at] == '_')) ++at;
    }
    if (s.compare(at, 2, tags[f]) != 0)
      return fail(std::string("expected '") + tags[f] + "' at character " + std::to_string(at + 1));
    at += 2;
    if (!parse_angle(s, at, *fields[f]))
      return fail(std::string("expected an angle in degrees after '") + tags[f] + "'");
  }
  if (at != s.size()) return fail("unexpected '" + std::string(stem.substr(at)) + "' after the view azimuth");
  for (const HemiDirection* d : {&n.light, &n.view}) {
    const char* what = d == &n.light ? "light" : "view";
    // Lights may be sampled below the horizon (a virtual acquisition lights fur from there).
    const float top = d == &n.light ? LowPassBtf::kMaxLightThetaDeg : 90.0f;
    if (!(d->theta_deg <= top))
      return fail(std::string(what) + " elevation " + std::to_string(int(d->theta_deg)) + " is beyond " +
                  std::to_string(int(top)) + " degrees");
    if (!(d->phi_deg < 360))
      return fail(std::string(what) + " azimuth " + std::to_string(int(d->phi_deg)) +
                  " is not below 360 degrees");
  }
  return n;
}

LowPassBtf import_btf(const fs::path& source, const BtfImportOptions& options, BtfImportReport* report) {
  const std::string src = source.string();
  PELT_CHECK(options.k >= 1) << "K = " << options.k;
  std::error_code ec;
  if (!fs::exists(source, ec)) throw InputError(src, "no such file or folder");
  const bool is_zip = !fs::is_directory(source, ec);
  std::unique_ptr<ZipReader> zip;
  ImageList list;
  if (is_zip) {
    zip = std::make_unique<ZipReader>(source);
    list_zip(*zip, src, list);
  } else {
    list_folder(source, list);
  }
  const std::vector<Item>& items = list.items;
  if (items.empty()) {
    throw InputError(
        src,
        "no BTF images found (expected images named like 'tl015 pl000 tv030 pv060.jpg', or per-view "
        "folders 'tv030_pv060/' of 'tl015_pl000_tv030_pv060.png')");
  }
  const ImageGrid grid = image_grid(items, src);
  GridReader reader{items, grid, zip.get(), options.k, src};
  LowPassBtf btf = reader.read();
  const int w = reader.width, h = reader.height;

  uint64_t stored = 0;
  for (const Item& it : items) stored += it.bytes;
  const char* layout = grid.utia ? "UTIA" : "UBO2003/ATRIUM";
  btf.description = "imported from " + source.filename().string() + " (" + layout + ", " +
                    std::to_string(items.size()) + " images of " + std::to_string(w) + " x " +
                    std::to_string(h) + " texels), low-pass K = " + std::to_string(options.k);
  if (report) {
    report->layout = layout;
    report->container = zip ? "zip" : "folder";
    report->images = items.size();
    report->views = int(grid.views.size());
    report->lights = int(grid.lights.size());
    report->width = w;
    report->height = h;
    report->stored_bytes = stored;
    report->raw_bytes = uint64_t(items.size()) * uint64_t(w) * uint64_t(h) * 3;
    report->ignored_files = list.ignored;
  }
  return btf;
}

}  // namespace pelt
