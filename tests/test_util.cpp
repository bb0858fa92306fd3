#include "test_util.h"

#include "core/error.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <link.h>
#include <sys/wait.h>
#include <unistd.h>

namespace homotex::test {

TempDir::TempDir(const std::string& tag)
{
    static std::atomic<int> n{0};
    path = std::filesystem::temp_directory_path() / ("homotex_test_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
}

TempDir::~TempDir()
{
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
}

std::size_t TempDir::count() const
{
    std::size_t c = 0;
    for (auto& e : std::filesystem::directory_iterator(path)) (void)e, ++c;
    return c;
}

namespace {
std::string slurp(const std::filesystem::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}
}   // namespace

RunResult run_homotex(const std::string& args, const std::string& stdin_text)
{
    TempDir io("run");
    const std::string in = io.file("stdin"), out = io.file("stdout"), err = io.file("stderr");
    {
        std::ofstream f(in, std::ios::binary);
        f << stdin_text;
    }
    const std::string cmd = std::string("'") + HOMOTEX_EXE + "' " + args + " <'" + in + "' >'" + out + "' 2>'" + err + "'";
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

nlohmann::json gltf_json(const std::string& file)
{
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    if (bytes.rfind("glTF", 0) != 0) return nlohmann::json::parse(bytes);
    // .glb: a 12-byte header, then the JSON chunk: its length (4 bytes, little-endian), "JSON", the text.
    REQUIRE(bytes.size() >= 20);
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    REQUIRE(bytes.size() >= 20 + std::size_t(length));
    return nlohmann::json::parse(bytes.substr(20, length));
}

bool all_double_sided(const std::string& file)
{
    const nlohmann::json j = gltf_json(file);
    if (!j.contains("materials") || j["materials"].empty()) return false;
    for (const auto& m : j["materials"])
        if (!m.value("doubleSided", false)) return false;
    return true;
}

nlohmann::json validate_gltf(const std::string& file)
{
    const std::string out = file + ".report";
    const std::string cmd = std::string("'") + HOMOTEX_NODE + "' '" + HOMOTEX_SOURCE_DIR + "/scripts/validate-gltf.js' '" + file + "' > '" + out + "'";
    const int rc = std::system(cmd.c_str());
    std::ifstream in(out);
    std::string line;
    std::getline(in, line);
    std::remove(out.c_str());
    INFO("validator exit " << rc << ": " << line);
    REQUIRE(!line.empty());
    return nlohmann::json::parse(line);
}

int count_lines(const std::string& s)
{
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

void check_bad_input(const std::vector<BadInput>& cases, const TempDir& dir)
{
    const std::size_t files = dir.count();
    for (const BadInput& c : cases) {
        const auto r = run_homotex(c.args, c.stdin_text);
        INFO(c.args << "\nstderr: " << r.err);
        CHECK(r.exit_code != 0);
        CHECK(r.err.rfind("homotex: " + c.expect, 0) == 0);
        CHECK(count_lines(r.err) == 1);
        CHECK(dir.count() == files);
    }
}

void check_validator_clean(const std::string& file)
{
    if (std::string(HOMOTEX_NODE).empty()) {
        if (std::getenv("HOMOTEX_REQUIRE_VALIDATOR"))
            FAIL("the glTF validator needs Node.js, which was not found when the tests were configured (scripts/setup installs it)");
        WARN("glTF validator skipped for " << file << ": Node.js was not found when the tests were configured");
        return;
    }
    const nlohmann::json report = validate_gltf(file);
    INFO(file << ": " << report.dump());
    CHECK(report["errors"] == 0);
    CHECK(report["warnings"] == 0);
}

std::string file_bytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

std::string read_error(const std::string& path, const ReadOptions& opt)
{
    try {
        read_volume(path, opt);
    } catch (const InputError& e) {
        return e.what();
    }
    return "no error";
}

bool library_loaded(const std::string& name)
{
    struct Query {
        const std::string* name;
        bool found;
    } q{&name, false};
    dl_iterate_phdr(
        [](dl_phdr_info* info, std::size_t, void* data) {
            auto* q = static_cast<Query*>(data);
            if (info->dlpi_name && std::string(info->dlpi_name).find(*q->name) != std::string::npos) q->found = true;
            return 0;
        },
        &q);
    return q.found;
}

std::string homotex_libraries()
{
    FILE* p = ::popen(("ldd " + std::string(HOMOTEX_EXE)).c_str(), "r");
    REQUIRE(p);
    std::string ldd;
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p)) ldd += buf;
    ::pclose(p);
    REQUIRE(ldd.find("libtbb") != std::string::npos);   // ldd did list the libraries
    return ldd;
}

}   // namespace homotex::test
