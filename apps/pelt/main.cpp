// pelt: command-line entry point. Parses arguments, runs the chosen subcommand, and maps errors
// to exit codes: 0 done; 2 bad usage or bad input (message naming the file); 1 anything else.

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/core/progress.h>
#include <pelt/core/simd.h>
#include <pelt/core/text.h>
#include <pelt/io/atomic_file.h>

#include "commands.h"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

namespace pelt::cli {

Common& common() {
  static Common c;
  return c;
}

void add_common_options(CLI::App& sub) {
  sub.add_option("--threads", common().threads, "Worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber);
}

namespace {
std::vector<std::pair<int, RegisterFn>>& registry() {
  static std::vector<std::pair<int, RegisterFn>> r;
  return r;
}
}  // namespace

Registration::Registration(int order, RegisterFn fn) {
  registry().emplace_back(order, fn);
}

void register_all(CLI::App& app) {
  auto r = registry();
  std::stable_sort(r.begin(), r.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [order, fn] : r) fn(app);
}

namespace {
// --memory-limit BYTES, -q and -v on `app` and every subcommand below it (so they may come before
// or after a subcommand's name).
void add_global_options_below(CLI::App& app) {
  static const CLI::Validator kBytes(
      [](std::string& v) {
        size_t b = 0;
        return parse_byte_size(v, b)
                   ? std::string()
                   : "expected a byte count such as 4G, 512M or 1000000, got " + quote_bytes(v);
      },
      "BYTES");
  // The ceiling large allocations are checked against (core/memory.h).
  app.add_option_function<std::string>(
         "--memory-limit",
         [](const std::string& v) {
           size_t b = 0;
           parse_byte_size(v, b);
           set_memory_ceiling(b);
         },
         "Refuse work that would need more memory than this (K, M, G suffixes; default: 80% of RAM, or "
         "PELT_MEMORY_LIMIT)")
      ->check(kBytes);
  app.add_flag("-q,--quiet", common().quiet,
               "No progress on stderr (what was written is still said on stdout)");
  app.add_flag("-v,--verbose", common().verbose,
               "Also print the settings, every file read and the time taken");
  // Defaults shown in --help: an empty list has none to show.
  for (CLI::Option* o : app.get_options())
    if (o->get_default_str() == "[]") o->default_str("");
  for (CLI::App* sub : app.get_subcommands({})) add_global_options_below(*sub);
}

}  // namespace

// "pelt unit synth".
std::string command_path(const CLI::App& app) {
  std::string path = app.get_name();
  for (const CLI::App* at = app.get_parent(); at; at = at->get_parent()) path = at->get_name() + " " + path;
  return path;
}

namespace {
// The names `app` knows: its options' long names and its subcommands'.
std::vector<std::string> known_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* o : app.get_options())
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
  for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  return names;
}
}  // namespace

void add_global_options(CLI::App& app) {
  add_global_options_below(app);
}

void apply_common_options() {
  set_thread_count(common().threads);
  set_progress_quiet(common().quiet);
  static bool told = false;
  if (common().verbose && !told) {
    told = true;
    verbose_note(std::to_string(thread_count()) + " worker threads, memory limit " +
                 format_bytes(memory_ceiling()));
  }
}

// "pelt 0.9.0" and what this build can do.
std::string version_text() {
  std::string s = std::string("pelt ") + PELT_VERSION + "\nfeatures: ";
#ifdef PELT_HAVE_GL
  s += "OpenGL backend (--backend gl, EGL)";
#else
  s += "no OpenGL backend";
#endif
#ifdef PELT_HAVE_VIEWER
  s += ", viewer (pelt view)";
#else
  s += ", no viewer";
#endif
  s += std::string(", SIMD ") + simd_level();
  return s;
}

}  // namespace pelt::cli

namespace pelt::cli {
namespace {

// The deepest subcommand the command line chose (for usage and suggestions).
const CLI::App* chosen_command(const CLI::App& app) {
  const CLI::App* at = &app;
  while (!at->get_subcommands().empty()) at = at->get_subcommands().front();
  return at;
}

// A command that needs a subcommand: a misspelt one is the likely cause. Rewrites `message` to
// say so when an argument is near one of its subcommands' names.
std::string subcommand_hint(const CLI::App* at, int argc, char** argv, std::string& message) {
  std::string hint;
  if (at->get_subcommands({}).empty() || !at->get_subcommands().empty()) return hint;
  std::vector<std::string> subs;
  for (const CLI::App* sub : at->get_subcommands({})) subs.push_back(sub->get_name());
  for (int i = 1; i < argc && hint.empty(); ++i) {
    const std::string a = argv[i];
    if (a.empty() || a[0] == '-' || std::find(subs.begin(), subs.end(), a) != subs.end()) continue;
    hint = did_you_mean(a, subs);
    if (!hint.empty()) message = quote_bytes(a) + ": not a command of " + command_path(*at);
  }
  return hint;
}

// An unknown option or subcommand: the nearest name the chosen command knows.
std::string extras_hint(const CLI::App* at, const CLI::ParseError& e) {
  std::string hint;
  const std::vector<std::string> names = known_names(*at);
  // CLI11 lists them after the message's last ": ", separated by spaces.
  const std::string msg = e.what();
  const size_t colon = msg.rfind(": ");
  std::string rest = colon == std::string::npos ? std::string() : msg.substr(colon + 2);
  for (size_t b = 0; b < rest.size() && hint.empty();) {
    size_t end = rest.find(' ', b);
    if (end == std::string::npos) end = rest.size();
    const std::string word = rest.substr(b, end - b);
    hint = did_you_mean(word.substr(0, word.find('=')), names);
    b = end + 1;
  }
  return hint;
}

// The message, a suggestion, and the usage of the subcommand that failed, named from the top
// ("pelt unit sheet").
int report_parse_error(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  std::string message = e.what();
  std::string hint = subcommand_hint(chosen_command(app), argc, argv, message);
  if (dynamic_cast<const CLI::ExtrasError*>(&e) && hint.empty()) hint = extras_hint(chosen_command(app), e);
  std::fprintf(stderr, "pelt: error: %s%s\n", message.c_str(), hint.c_str());
  std::fprintf(stderr, "%s", app.help("", CLI::AppFormatMode::Normal).c_str());
  return 2;
}

void check_memory_env() {
  if (const char* env = std::getenv("PELT_MEMORY_LIMIT")) {
    size_t b = 0;
    if (!parse_byte_size(env, b))
      throw UsageError("PELT_MEMORY_LIMIT: expected a byte count such as 4G, 512M or 1000000, got " +
                       quote_bytes(env));
  }
}

// -v: every file read and the time taken.
void note_done(std::chrono::steady_clock::time_point t0) {
  if (!common().verbose) return;
  for (const auto& p : noted_inputs()) verbose_note("read " + p.string());
  verbose_note(
      "done in " +
      compact_number(
          std::round(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 100) /
          100) +
      " s");
}

void configure(CLI::App& app) {
  app.set_version_flag("--version", version_text());
  app.require_subcommand(1);
  app.fallthrough(false);
  app.option_defaults()->always_capture_default();  // every option's default in --help
  register_all(app);
  add_global_options(app);
  // Runs once parsing is done, before the subcommand's callback.
  app.parse_complete_callback([] { apply_common_options(); });
}

}  // namespace
}  // namespace pelt::cli

int main(int argc, char** argv) {
  using namespace pelt;
  // Frames allocate and free the same large image and tile buffers every time. By default glibc
  // serves blocks above 128 KiB with fresh mmaps, so every frame paid a page fault (and the
  // kernel's zeroing) for every 4 KiB of every buffer; keeping them in the heap lets frames reuse
  // the memory. Measured: see docs/performance.md.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{
      "pelt: renders fur, carpet and towel on arbitrary meshes with view-dependent micropolygons "
      "and a low-pass-filtered BTF",
      "pelt"};
  cli::configure(app);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    cli::check_memory_env();
    app.parse(argc, argv);
    cli::note_done(t0);
    return 0;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return cli::report_parse_error(app, e, argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "pelt: error: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "pelt: error: %s\n", e.what());
    return 2;
  } catch (const MemoryLimitError& e) {
    // Input errors wrap their own with the file and key; what is left came from the command's
    // options, so the message names the command.
    const std::string path = cli::command_path(*cli::chosen_command(app));
    std::fprintf(stderr, "pelt: error: %s: %s\n", path.substr(path.find(' ') + 1).c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pelt: error: %s\n", e.what());
    return 1;
  }
}
