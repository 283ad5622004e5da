// pelt: command-line entry point. Parses arguments, runs the chosen subcommand, and maps errors
// to exit codes: 0 done; 2 bad usage or bad input (message naming the file); 1 anything else.

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/core/progress.h>

#include "commands.h"

#include <malloc.h>

#include <algorithm>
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
  sub.add_flag("-q,--quiet", common().quiet, "No progress output");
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

// --memory-limit BYTES, on the top level and on every subcommand (so it may come before or after
// the subcommand's name): the ceiling large allocations are checked against (core/memory.h).
void add_memory_limit_option(CLI::App& app) {
  static const CLI::Validator kBytes(
      [](std::string& v) {
        size_t b = 0;
        return parse_byte_size(v, b) ? std::string()
                                     : "expected a byte count such as 4G, 512M or 1000000, got '" + v + "'";
      },
      "BYTES");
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
  for (CLI::App* sub : app.get_subcommands({})) add_memory_limit_option(*sub);
}

void apply_common_options() {
  set_thread_count(common().threads);
  set_progress_quiet(common().quiet);
}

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
  app.set_version_flag("--version", std::string("pelt ") + PELT_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  cli::register_all(app);
  cli::add_memory_limit_option(app);
  try {
    if (const char* env = std::getenv("PELT_MEMORY_LIMIT")) {
      size_t b = 0;
      if (!parse_byte_size(env, b))
        throw UsageError(
            std::string("PELT_MEMORY_LIMIT: expected a byte count such as 4G, 512M or 1000000, got '") + env +
            "'");
    }
    app.parse(argc, argv);
    return 0;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "pelt: error: %s\n", e.what());
    // Print the usage of the subcommand that failed, if one was chosen.
    const CLI::App* failed = &app;
    for (const CLI::App* sub = &app; sub;) {
      const auto subs = sub->get_subcommands();
      if (subs.empty()) break;
      failed = sub = subs.front();
    }
    std::fprintf(stderr, "%s", failed->help("", CLI::AppFormatMode::Normal).c_str());
    return 2;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "pelt: error: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "pelt: error: %s\n", e.what());
    return 2;
  } catch (const MemoryLimitError& e) {
    std::fprintf(stderr, "pelt: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pelt: error: %s\n", e.what());
    return 1;
  }
}
