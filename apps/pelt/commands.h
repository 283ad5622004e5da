#pragma once
// Subcommands of the pelt command line. Each registers itself on the CLI11 app with its options
// and a callback; the callback fills an options struct and calls the library. Only apps/ prints
// results and chooses exit codes (main.cpp).

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace pelt::cli {

// Options every subcommand shares.
struct Common {
  int threads = 0;
  bool quiet = false;
};
Common& common();

// Each cmd_*.cpp registers its subcommand with a static Registration, so adding a command
// touches no other file: `static Registration reg(30, register_render);`. `order` sorts --help.
using RegisterFn = void (*)(CLI::App&);
struct Registration {
  Registration(int order, RegisterFn fn);
};
// Calls every registered function in order.
void register_all(CLI::App& app);

// Adds --threads and --quiet to a subcommand.
void add_common_options(CLI::App& sub);
// Adds --memory-limit to `app` and all its subcommands, recursively (main.cpp does it once).
void add_memory_limit_option(CLI::App& app);
// Applies the common options (thread count, progress) before work starts.
void apply_common_options();

}  // namespace pelt::cli
