// homotex: size-preserving pattern mapping on iso-surfaces of volumes.
#include "cli/commands.h"
#include "core/error.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iterator>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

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

// Edits (insertions, deletions, substitutions) between a and b.
std::size_t edit_distance(const std::string& a, const std::string& b)
{
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
            diag = up;
        }
    }
    return row[b.size()];
}

// The candidate `word` abbreviates, if only one starts with it; else the nearest, if near enough
// to be a likely typo (at most a third of its letters, and at least 2, edited); else empty.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates)
{
    std::vector<std::string> starts;
    std::copy_if(candidates.begin(), candidates.end(), std::back_inserter(starts), [&](const std::string& c) { return c.rfind(word, 0) == 0; });
    if (starts.size() == 1) return starts[0];
    std::string best;
    std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
    for (const std::string& c : candidates)
        if (const std::size_t d = edit_distance(word, c); d < best_d) best = c, best_d = d;
    return best;
}

// A parse error as one line: an argument nobody expected named (an unknown option or subcommand,
// with the nearest valid one), else CLI11's own message; with where --help is.
std::string usage_error(const CLI::App& app, const CLI::ParseError& e)
{
    // The command reached (e.g. "pattern check"), the deepest one parsed.
    const CLI::App* at = &app;
    std::string name;
    while (!at->get_subcommands().empty()) {
        at = at->get_subcommands().back();
        name += (name.empty() ? "" : " ") + at->get_name();
    }
    const std::string help = "see 'homotex " + (name.empty() ? "" : name + " ") + "--help'", prefix = name.empty() ? "" : name + ": ";
    // Its subcommands, and its options with those of its option groups (nameless subcommands).
    std::vector<std::string> commands, names;
    auto add_names = [&](const CLI::App* from) {
        for (const CLI::Option* o : from->get_options())
            for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
    };
    add_names(at);
    for (const CLI::App* s : at->get_subcommands({})) {
        if (s->get_name().empty())
            add_names(s);
        else
            commands.push_back(s->get_name());
    }
    for (const std::string& arg : at->remaining()) {
        if (arg.rfind("-", 0) == 0) {
            const std::string option = arg.substr(0, arg.find('='));
            const std::string near = nearest(option, names);
            return prefix + "unknown option " + option + (near.empty() ? "" : " (did you mean " + near + "?)") + "; " + help;
        }
        if (!commands.empty()) {
            const std::string near = nearest(arg, commands);
            return prefix + "unknown command '" + arg + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; " + help;
        }
    }
    if (!commands.empty() && at->get_subcommands().empty()) {
        std::string list;
        for (const std::string& c : commands) list += (list.empty() ? "" : ", ") + c;
        return prefix + "a command is required (" + list + "); " + help;
    }
    return prefix + homotex::one_line(e.what()) + "; " + help;
}
}   // namespace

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
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // A usage error: one line, exit 2 (bad input is 1).
        std::fprintf(stderr, "homotex: %s\n", usage_error(app, e).c_str());
        return 2;
    } catch (const homotex::InputError& e) {
        std::fprintf(stderr, "homotex: %s\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr,
                     "homotex: %s: out of memory: the input needs more than this machine can give (--max-voxels, --max-triangles and --max-texture bound it)\n",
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
