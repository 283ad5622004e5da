// The outputs of `pelt render` (render_output.h).
#include "render_output.h"

#include "commands.h"

#include <pelt/core/error.h>
#include <pelt/io/image_io.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <limits>

namespace fs = std::filesystem;

namespace pelt::cli {
namespace {

// Box filter of `factor` x `factor` blocks. With alpha (2 or 4 channels) the colours are weighted
// by it; `nearest` keeps each block's smallest value (depth).
Image downsample(const Image& in, int factor, bool nearest) {
  if (in.empty() || factor <= 1) return in;
  const int w = in.width() / factor, h = in.height() / factor, n = in.channels();
  const bool alpha = !nearest && (n == 2 || n == 4);
  Image out(w, h, n);
  std::vector<double> sum(static_cast<size_t>(n));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::fill(sum.begin(), sum.end(), nearest ? std::numeric_limits<double>::infinity() : 0.0);
      for (int j = 0; j < factor; ++j)
        for (int i = 0; i < factor; ++i) {
          const float* p = in.pixel(x * factor + i, y * factor + j);
          const double a = alpha ? p[n - 1] : 1.0;
          for (int c = 0; c < n; ++c) {
            if (nearest)
              sum[size_t(c)] = std::min(sum[size_t(c)], double(p[c]));
            else
              sum[size_t(c)] += (alpha && c == n - 1) ? p[c] : p[c] * a;
          }
        }
      float* o = out.pixel(x, y);
      const double area = double(factor) * factor, a_sum = alpha ? sum[size_t(n - 1)] : area;
      for (int c = 0; c < n; ++c) {
        if (nearest)
          o[c] = float(sum[size_t(c)]);
        else if (alpha && c == n - 1)
          o[c] = float(sum[size_t(c)] / area);
        else
          o[c] = a_sum > 0 ? float(sum[size_t(c)] / a_sum) : 0.0f;
      }
    }
  return out;
}

// One value per `factor` x `factor` block, its centre sample's (ids cannot be averaged).
Image sample_centres(const Image& in, int factor) {
  if (in.empty() || factor <= 1) return in;
  Image out(in.width() / factor, in.height() / factor, in.channels());
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x)
      std::copy_n(in.pixel(x * factor + factor / 2, y * factor + factor / 2), in.channels(), out.pixel(x, y));
  return out;
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The coverage: the pattern's last channel (the fraction of thresholds, and of samples, drawn).
Image coverage_of(const Image& pattern) {
  Image c(pattern.width(), pattern.height(), 1);
  const int n = pattern.channels();
  for (size_t i = 0; i < c.pixel_count(); ++i) c.data()[i] = pattern.data()[i * size_t(n) + size_t(n - 1)];
  return c;
}

void write_multilayer(const fs::path& path, const Frame& f, ExrPrecision precision,
                      const ImageMetadata& meta) {
  const Image final4 = f.final.converted(4), btf4 = f.surface.converted(4);
  std::vector<ExrLayer> layers{{&final4, {"R", "G", "B", "A"}},
                               {&btf4, {"btf.R", "btf.G", "btf.B", "btf.A"}}};
  Image pattern4, coverage;
  if (!f.pattern.empty()) {
    pattern4 = f.pattern.converted(4), coverage = coverage_of(f.pattern);
    layers.push_back({&pattern4, {"pattern.R", "pattern.G", "pattern.B", "pattern.A"}});
    layers.push_back({&coverage, {"coverage.Y"}});
  }
  if (!f.depth.empty()) layers.push_back({&f.depth, {"depth.Z"}});
  if (!f.normal.empty()) layers.push_back({&f.normal, {"N.X", "N.Y", "N.Z"}});
  if (!f.point_id.empty()) layers.push_back({&f.point_id, {"pointid.id"}, true});
  write_exr_layers(path, layers, precision, meta);
}

}  // namespace

void downsample_frame(Frame& f, int factor) {
  if (factor <= 1) return;
  f.final = downsample(f.final, factor, false);
  f.surface = downsample(f.surface, factor, false);
  f.pattern = downsample(f.pattern, factor, false);
  f.depth = downsample(f.depth, factor, true);
  f.normal = downsample(f.normal, factor, false);  // the mean normal, not renormalised
  f.point_id = sample_centres(f.point_id, factor);
}

std::vector<fs::path> FrameFiles::all(bool has_pattern, bool has_depth) const {
  std::vector<fs::path> v{output};
  if (layers.empty()) return v;
  const std::string ext = lower(output.extension().string());
  auto add = [&](const std::string& layer, const std::string& e) {
    v.push_back(layers / (layer + suffix + e));
  };
  if (has_pattern) {
    add("pattern", ext);
    if (ext == ".png") add("pattern", ".exr");  // unclamped: the gray is a modulation around 1
    add("coverage", ext);
  }
  add("btf", ext), add("final", ext);
  if (ext == ".exr" && has_depth) {
    add("depth", ext), add("normal", ext);
    if (has_pattern) add("pointid", ext);
  }
  return v;
}

void write_frame(const FrameFiles& files, const Frame& f, ExrPrecision precision, const ImageMetadata& meta) {
  const bool exr = lower(files.output.extension().string()) == ".exr";
  const std::vector<fs::path> paths = files.all(!f.pattern.empty(), !f.depth.empty());
  std::vector<fs::path> written;
  bool made_layers = false;
  try {
    if (exr)
      write_multilayer(files.output, f, precision, meta);
    else
      write_image(files.output, f.final, precision, meta);
    written.push_back(files.output);
    if (!files.layers.empty()) {
      std::error_code ec;
      made_layers = !fs::exists(files.layers, ec);
      fs::create_directories(files.layers, ec);
      if (ec) throw InputError(files.layers.string(), "cannot create the layers folder: " + ec.message());
    }
    for (size_t i = 1; i < paths.size(); ++i) {
      const fs::path& p = paths[i];
      const std::string stem = p.stem().string(), layer = stem.substr(0, stem.size() - files.suffix.size());
      if (layer == "coverage") {
        const Image c = coverage_of(f.pattern);
        if (exr)
          write_exr_layers(p, {{&c, {"Y"}}}, precision, meta);
        else
          write_png_data(p, c);
      } else if (layer == "depth") {
        write_exr_layers(p, {{&f.depth, {"Z"}}}, precision, meta);
      } else if (layer == "normal") {
        write_exr_layers(p, {{&f.normal, {"X", "Y", "Z"}}}, precision, meta);
      } else if (layer == "pointid") {
        write_exr_layers(p, {{&f.point_id, {"id"}}}, ExrPrecision::Float, meta);  // half holds ids to 2048
      } else if (layer == "pattern") {
        // The pattern's gray is a modulation around 1 (unit.normalize), above 1 on the bright
        // strands: the PNG shows it clamped, the EXR holds it exactly.
        write_image(p, f.pattern, lower(p.extension().string()) == ".exr" ? ExrPrecision::Float : precision,
                    meta);
      } else {
        write_image(p, layer == "btf" ? f.surface : f.final, precision, meta);
      }
      written.push_back(p);
    }
  } catch (...) {
    std::error_code ec;
    for (const fs::path& p : written) fs::remove(p, ec);
    if (made_layers) fs::remove(files.layers, ec);
    throw;
  }
}

// ---- Video

VideoWriter::VideoWriter(fs::path path, double fps) : path_(std::move(path)), fps_(fps) {
  ffmpeg_ = find_on_path("ffmpeg").string();
  if (ffmpeg_.empty())
    throw InputError(path_.string(),
                     "--video needs ffmpeg, which is not on PATH (install it, or render "
                     "the frames and encode them yourself)");
  const fs::path dir = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on `"." + std::string&&`.
  std::string name = ".";
  name += path_.stem().string();
  name += ".tmp-";
  name += std::to_string(getpid());
  name += path_.extension().string();  // ffmpeg picks the container by the extension
  temp_ = dir / name;
}

VideoWriter::~VideoWriter() {
  if (pipe_) {
    std::fclose(pipe_);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  std::error_code ec;
  fs::remove(temp_, ec);
}

void VideoWriter::start(int width, int height) {
  width_ = width, height_ = height;
  int fds[2];
  if (pipe(fds) != 0) throw InputError(path_.string(), "cannot start ffmpeg (no pipe)");
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  const std::string rate = std::to_string(fps_);
  const std::string out = temp_.string();
  // Even sizes for yuv420p: one pixel of padding where the frame is odd.
  std::vector<std::string> args{ffmpeg_,     "-nostdin", "-hide_banner",
                                "-loglevel", "error",    "-y",
                                "-f",        "rawvideo", "-pix_fmt",
                                "rgb24",     "-s",       size,
                                "-r",        rate,       "-i",
                                "pipe:0",    "-vf",      "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                "-pix_fmt",  "yuv420p",  out};
  // -nostdin keeps ffmpeg from reading keys from the terminal; its input is the pipe, "pipe:0".
  pid_ = fork();
  if (pid_ < 0) throw InputError(path_.string(), "cannot start ffmpeg (fork failed)");
  if (pid_ == 0) {
    dup2(fds[0], 0);
    close(fds[0]), close(fds[1]);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(ffmpeg_.c_str(), argv.data());
    _exit(127);
  }
  close(fds[0]);
  pipe_ = fdopen(fds[1], "wb");
  std::signal(SIGPIPE, SIG_IGN);  // ffmpeg failing shows as a write error, then its exit status
}

void VideoWriter::add(const Image& final) {
  if (!pipe_) start(final.width(), final.height());
  PELT_CHECK(final.width() == width_ && final.height() == height_);
  const Image rgb = final.converted(3);
  std::vector<uint8_t> px(rgb.data().size());
  for (size_t i = 0; i < px.size(); ++i) px[i] = linear_to_srgb8(rgb.data()[i]);
  if (std::fwrite(px.data(), 1, px.size(), pipe_) != px.size()) finish();  // throws with ffmpeg's status
}

void VideoWriter::finish() {
  if (!pipe_) throw InputError(path_.string(), "no frames to encode");
  std::fclose(pipe_);
  pipe_ = nullptr;
  int status = 0;
  waitpid(pid_, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(path_.string(), "ffmpeg failed (exit status " +
                                         std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  std::error_code ec;
  fs::rename(temp_, path_, ec);
  if (ec) throw InputError(path_.string(), "cannot move the video into place: " + ec.message());
}

}  // namespace pelt::cli
