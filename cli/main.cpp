// homotex: size-preserving pattern mapping on iso-surfaces of volumes.
#include "cli/commands.h"
#include "core/error.h"

#include <cstdio>
#include <exception>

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
    } catch (const std::exception& e) {
        std::fprintf(stderr, "homotex: %s\n", e.what());
        return 1;
    }
    return 0;
}
