// pelt acquire: virtual acquisition of a material unit and a BTF with Blender's Cycles
// (tools/reference/acquire.py renders explicit strands; pelt checks, runs and installs).
#include <pelt/btf/import.h>
#include <pelt/btf/pbtf.h>
#include <pelt/core/error.h>
#include <pelt/core/text.h>
#include <pelt/scene/scene_desc.h>

#include "commands.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

extern char** environ;

namespace pelt::cli {

namespace {

namespace fs = std::filesystem;

struct AcquireOptions {
  std::string material, unit, btf, pbtf, blender, script, unit_light = "furnace";
  int seed = 1, samples = 0, btf_size = 16, unit_size = 128, views = 0, lowpass = 1;
  // 0 / negative: the script's defaults (the reference grooms' description).
  double density = 0, elevation = -1, strand_length = 0;
  bool force = false;
};

fs::path find_blender(const std::string& given) {
  const char* install = "install it with `apt-get install -y --no-install-recommends blender python3-numpy`";
  if (!given.empty()) {
    if (access(given.c_str(), X_OK) != 0 || fs::is_directory(given))
      throw UsageError("--blender " + given + ": not an executable (" + install + ")");
    return given;
  }
  if (const char* env = std::getenv("PELT_BLENDER"); env && *env) {
    if (access(env, X_OK) != 0 || fs::is_directory(env))
      throw UsageError(std::string("PELT_BLENDER=") + env + ": not an executable (" + install + ")");
    return env;
  }
  fs::path p = find_on_path("blender");
  if (p.empty())
    throw UsageError(
        std::string("pelt acquire needs Blender (its Cycles renders the strands), and `blender` is "
                    "not on PATH: ") +
        install + ", or give --blender PATH");
  return p;
}

fs::path find_script(const std::string& given) {
  const fs::path p = given.empty()
                         ? default_scene_path().parent_path().parent_path() / "tools/reference/acquire.py"
                         : fs::path(given);
  if (!fs::is_regular_file(p))
    throw InputError(p.string(), "the acquisition script was not found (give --script)");
  return p;
}

// Refuses an existing output unless --force; a path whose folder is missing is refused too.
void check_output(const std::string& path, const char* option, bool force) {
  if (path.empty()) return;
  const fs::path p(path);
  std::error_code ec;
  if (fs::exists(fs::symlink_status(p, ec)) && !force)
    throw UsageError(std::string(option) + " " + path + ": exists (give --force to replace it)");
  const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(parent)) throw InputError(path, "its folder " + parent.string() + " does not exist");
}

// A fresh folder beside `final` for the script to fill.
fs::path temp_beside(const fs::path& final_path) {
  fs::path t = final_path;
  t += ".acquire-" + std::to_string(getpid());
  std::error_code ec;
  fs::remove_all(t, ec);
  fs::create_directories(t);
  return t;
}

// Moves `temp` onto `final`, replacing what is there (checked by check_output).
void install(const fs::path& temp, const fs::path& final_path) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(final_path, ec))) fs::remove_all(final_path);
  fs::rename(temp, final_path);
}

// Runs args[0] with args and waits; with `silent`, its stdout (Blender's progress lines) goes to
// /dev/null, its stderr (the errors) stays.
int run_child(const std::vector<std::string>& args, bool silent) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (silent) posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) throw std::runtime_error("could not start " + args[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waiting for " + args[0] + " failed");
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

void run_acquire(const AcquireOptions& o) {
  apply_common_options();
  if (o.material != "fur" && o.material != "carpet" && o.material != "towel")
    throw UsageError("--material must be fur, carpet or towel, got '" + o.material + "'");
  if (o.unit.empty() && o.btf.empty() && o.pbtf.empty())
    throw UsageError("nothing to acquire: give --unit DIR, --btf DIR and/or --pbtf OUT.pbtf");
  if (o.btf_size < 4 || o.btf_size > 512) throw UsageError("--btf-size must be in [4, 512]");
  if (o.unit_size < 8 || o.unit_size > 1024) throw UsageError("--unit-size must be in [8, 1024]");
  if (o.lowpass < 1 || o.lowpass > o.btf_size) throw UsageError("--lowpass must be in [1, --btf-size]");
  check_output(o.unit, "--unit", o.force);
  check_output(o.btf, "--btf", o.force);
  check_output(o.pbtf, "--pbtf", o.force);
  const fs::path blender = find_blender(o.blender);
  const fs::path script = find_script(o.script);

  std::vector<fs::path> temps;
  struct Cleanup {
    std::vector<fs::path>& t;
    ~Cleanup() {
      std::error_code ec;
      for (const fs::path& p : t) fs::remove_all(p, ec);
    }
  } cleanup{temps};
  std::vector<std::string> args{blender.string(),
                                "-b",
                                "--factory-startup",
                                "--python-exit-code",
                                "3",
                                "--python",
                                script.string(),
                                "--",
                                "--material",
                                o.material,
                                "--seed",
                                std::to_string(o.seed),
                                "--unit-size",
                                std::to_string(o.unit_size),
                                "--btf-size",
                                std::to_string(o.btf_size)};
  args.insert(args.end(), {"--unit-light", o.unit_light});
  if (o.samples > 0) args.insert(args.end(), {"--samples", std::to_string(o.samples)});
  if (o.views > 0) args.insert(args.end(), {"--views", std::to_string(o.views)});
  if (o.density > 0) args.insert(args.end(), {"--density", compact_number(o.density)});
  if (o.elevation >= 0) args.insert(args.end(), {"--elevation", compact_number(o.elevation)});
  if (o.strand_length > 0) args.insert(args.end(), {"--strand-length", compact_number(o.strand_length)});
  fs::path unit_tmp, btf_tmp;
  if (!o.unit.empty()) {
    unit_tmp = temp_beside(o.unit);
    temps.push_back(unit_tmp);
    args.insert(args.end(), {"--unit-out", unit_tmp.string()});
  }
  if (!o.btf.empty() || !o.pbtf.empty()) {
    btf_tmp = temp_beside(o.btf.empty() ? fs::path(o.pbtf) : fs::path(o.btf));
    temps.push_back(btf_tmp);
    args.insert(args.end(), {"--btf-out", btf_tmp.string()});
  }
  std::fflush(stdout);
  const int rc = run_child(args, common().quiet);
  if (rc != 0)
    throw std::runtime_error(blender.string() + " failed (exit status " + std::to_string(rc) + ")");
  if (!o.pbtf.empty()) {
    BtfImportReport r;
    LowPassBtf b = import_btf(btf_tmp, BtfImportOptions{o.lowpass}, &r);
    // Where it came from (the import's own line names the temporary folder).
    b.description = "Cycles acquisition of " + o.material + " (pelt acquire --material " + o.material +
                    " --seed " + std::to_string(o.seed) + " --btf-size " + std::to_string(o.btf_size) +
                    (o.samples > 0 ? " --samples " + std::to_string(o.samples) : std::string()) + "), " +
                    std::to_string(r.images) + " images, low-pass K = " + std::to_string(o.lowpass);
    write_pbtf(o.pbtf, b);
    std::printf("wrote: %s (%d views x %d lights, K = %d)\n", o.pbtf.c_str(), r.views, r.lights, o.lowpass);
  }
  if (!o.unit.empty()) {
    install(unit_tmp, o.unit);
    std::printf("wrote: %s (material unit)\n", o.unit.c_str());
  }
  if (!o.btf.empty()) {
    install(btf_tmp, o.btf);
    std::printf("wrote: %s (BTF images, UBO2003 names)\n", o.btf.c_str());
  }
}

void register_acquire(CLI::App& app) {
  static AcquireOptions o;
  auto* sub = app.add_subcommand(
      "acquire",
      "Render a material unit and a BTF of explicit strands with Blender's Cycles (needs blender)");
  sub->add_option("--material", o.material,
                  "fur, carpet or towel (the strand model of tools/reference/grooms.py)")
      ->required();
  sub->add_option("--unit", o.unit, "Output material unit folder (unit.json + gray/alpha PNGs)");
  sub->add_option("--btf", o.btf, "Output folder of BTF images named 'tl015 pl000 tv030 pv060.png'");
  sub->add_option("--pbtf", o.pbtf, "Output low-pass BTF (.pbtf), imported from the images");
  sub->add_option("--lowpass", o.lowpass, "Texels a side of the .pbtf (as btf import --lowpass)");
  sub->add_option("--seed", o.seed, "Seed of the strands");
  sub->add_option("--samples", o.samples, "Cycles samples per pixel (default: 128 unit, 256 BTF)");
  sub->add_option("--unit-size", o.unit_size, "Unit image height in pixels");
  sub->add_option("--unit-light", o.unit_light,
                  "The unit's lighting: furnace (a white environment only: the pattern carries no light "
                  "direction), in-fur (the same with the lock among unseen neighbours over an unseen skin: "
                  "the fur's depth, bright tips and dark roots) or key (a key sun and a sun at the eye, "
                  "which put a light direction into it)")
      ->check(CLI::IsMember({"furnace", "in-fur", "key"}));
  sub->add_option("--btf-size", o.btf_size, "BTF image size in pixels (square)");
  sub->add_option("--density", o.density,
                  "Tufts per strand length of the BTF patch (default: the reference grooms')")
      ->check(CLI::Range(0.2, 20.0));
  sub->add_option("--elevation", o.elevation,
                  "Tilt elevation of the patch's tufts, degrees (default: the grooms')")
      ->check(CLI::Range(0.0, 90.0));
  sub->add_option("--strand-length", o.strand_length,
                  "Strand length in Blender units (default 0.04, the grooms' size: Cycles' hair is not "
                  "scale-invariant)")
      ->check(CLI::Range(1e-4, 100.0));
  sub->add_option("--views", o.views,
                  "Only the first N BTF views (a quick test; the set is then incomplete)");
  sub->add_flag("--force", o.force, "Replace existing outputs");
  sub->add_option("--blender", o.blender,
                  "The Blender executable (default: $PELT_BLENDER, or blender on PATH)");
  sub->add_option("--script", o.script, "The acquisition script (default: tools/reference/acquire.py)");
  add_common_options(*sub);
  sub->callback([] { run_acquire(o); });
}

Registration reg(75, register_acquire);

}  // namespace

}  // namespace pelt::cli
