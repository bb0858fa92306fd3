// homotex: size-preserving pattern mapping on iso-surfaces of volumes.
#include "cli/commands.h"
#include "core/error.h"

#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>

namespace {
// The input the command was given (its first positional argument), to name in errors that reach
// main without one: an allocation that failed, an index a library found out of range.
std::string input_of(const CLI::App& app)
{
    for (const CLI::App* sub : app.get_subcommands())
        for (const CLI::Option* o : sub->get_options())
            if (o->get_positional() && o->count() > 0 && !o->results().empty()) return o->results().front();
    return "homotex";
}
}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"homotex: paints a pattern onto the iso-surface of a volume at one size everywhere (Kurzion, Moller, Yagel 1998)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("homotex ") + HOMOTEX_VERSION);
    homotex::cli::add_info(app);
    homotex::cli::add_models(app);
    homotex::cli::add_pattern(app);
    homotex::cli::add_probe(app);
    homotex::cli::add_extract(app);
    homotex::cli::add_bake(app);
    homotex::cli::add_raycast(app);
    homotex::cli::add_render(app);
    homotex::cli::add_compare(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const homotex::InputError& e) {
        std::fprintf(stderr, "homotex: %s\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "homotex: %s: out of memory: the input needs more than this machine can give (--max-voxels, --max-triangles and --max-texture bound it)\n",
                     input_of(app).c_str());
        return 1;
    } catch (const std::out_of_range& e) {
        std::fprintf(stderr, "homotex: %s: an index or count in the input is out of range (%s)\n", input_of(app).c_str(), homotex::one_line(e.what()).c_str());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "homotex: %s\n", e.what());
        return 1;
    }
    return 0;
}
