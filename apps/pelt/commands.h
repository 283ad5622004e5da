#pragma once
// Subcommands of the pelt command line. Each registers itself on the CLI11 app with its options
// and a callback; the callback fills an options struct and calls the library. Only apps/ prints
// results and chooses exit codes (main.cpp).

#include <pelt/render/composite.h>
#include <pelt/scene/scene_desc.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

namespace pelt::cli {

// Options every subcommand shares.
struct Common {
  int threads = 0;
  bool quiet = false;    // -q: no progress or notes on stderr (results on stdout stay)
  bool verbose = false;  // -v: also the settings in force, every file read, and the time taken
  bool force = false;    // --force (commands that make data): replace an existing output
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

// Adds --threads to a subcommand that runs work in parallel.
void add_common_options(CLI::App& sub);
// Adds --memory-limit, -q/--quiet and -v/--verbose to `app` and all its subcommands, recursively
// (main.cpp does it once, after every command is registered), and shows every option's default
// in --help.
void add_global_options(CLI::App& app);
// The command as typed from the top: "pelt unit synth".
std::string command_path(const CLI::App& app);
// Applies the common options (thread count, progress, verbosity). main.cpp runs it once parsing
// is done, before the subcommand's callback; calling it again is harmless.
void apply_common_options();

// Adds --preset NAME (fur, carpet or towel; the caller's variable holds the default) to a command
// that synthesises a material.
void add_preset_option(CLI::App& sub, std::string& preset);

// ---- Outputs: checked before the work, so a run never works for minutes and then fails on its
// output path, and never replaces what the user has by accident. In shared.cpp.

// Adds --force ("replace an existing output") to a command that makes data (units, BTFs).
void add_force_option(CLI::App& sub);

// Records the run's inputs named on the command line as inputs (io/atomic_file.h note_input),
// before they are read, so an output naming one of them is refused before any work.
void note_inputs(const std::vector<std::filesystem::path>& inputs);
// An executable named `name` on PATH (an empty entry is the working folder, as a shell reads it),
// or empty.
std::filesystem::path find_on_path(const std::string& name);
// Every file a scene reads besides its unit folder: the scene file, each object's mesh, maps and
// groom, the BTF and the environment images (so no output may replace one of them).
std::vector<std::filesystem::path> scene_inputs(const SceneDesc& desc,
                                                const std::filesystem::path& scene_file);

// Whether an existing output file may be replaced: a render's image may (as every renderer's
// may); data (a .pbtf) only with --force.
enum class Replace { Yes, WithForce };

// Checks an output file before the work: its extension is one of `extensions` (".png", ...; any
// case), it is not an input of this run, not a folder, its folder exists, and, with
// Replace::WithForce, it does not exist unless --force was given. Throws InputError naming it.
void check_output_file(const std::filesystem::path& path, std::initializer_list<const char*> extensions,
                       Replace replace);

// Checks an output material unit folder before the work: its parent exists; it is not a file,
// not a folder of other things, holds no input of this run, and is no existing unit unless
// --force was given (an empty folder is fine). Throws InputError naming it.
void check_output_unit(const std::filesystem::path& dir);

// ---- Backends and names shared by render, bench and view. In shared.cpp.

// Adds --backend (a name of kBackendNames, scene/frame_renderer.h; default "cpu") to `sub`.
void add_backend_option(CLI::App& sub, std::string& backend);

// A composite mode for people: its scene-file name with spaces ("per pixel").
std::string composite_label(CompositeMode mode);

// Verbose (-v) notes on stderr: "pelt: ..." lines; nothing unless -v.
void verbose_note(const std::string& line);

}  // namespace pelt::cli
