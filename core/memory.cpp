#include "core/memory.h"

#include "core/error.h"

#include <sys/resource.h>

#include <cstdio>
#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

namespace homotex {

namespace {
constexpr std::uint64_t unknown = std::numeric_limits<std::uint64_t>::max();

// The "Key:  123 kB" line of a /proc file, in bytes; unknown when absent.
std::uint64_t proc_kb(const char* file, const std::string& key)
{
    std::ifstream f(file);
    std::string line;
    while (std::getline(f, line))
        if (line.compare(0, key.size() + 1, key + ":") == 0) {
            std::istringstream in(line.substr(key.size() + 1));
            std::uint64_t kb = 0;
            if (in >> kb) return kb * 1024;
        }
    return unknown;
}

// A cgroup file holding one number ("max", absent: unknown).
std::uint64_t number_in(const std::string& file)
{
    std::ifstream f(file);
    std::uint64_t v = 0;
    if (f >> v) return v;
    return unknown;
}

// The "key value" line of a cgroup's memory.stat (bytes); unknown when absent.
std::uint64_t stat_value(const std::string& file, const std::string& key)
{
    std::ifstream f(file);
    std::string k;
    std::uint64_t v = 0;
    while (f >> k >> v)
        if (k == key) return v;
    return unknown;
}

// What the process's memory cgroup still allows: v2's memory.max less memory.current, or v1's
// limit_in_bytes less usage_in_bytes, in the group /proc/self/cgroup names or, where the
// container shows its own group as the root, at the root.
std::uint64_t cgroup_room()
{
    std::ifstream f("/proc/self/cgroup");
    std::string line, v2, v1;
    while (std::getline(f, line)) {
        if (line.rfind("0::", 0) == 0) v2 = line.substr(3);
        const std::size_t at = line.find(":memory:");
        if (at != std::string::npos) v1 = line.substr(at + 8);
    }
    // The usage counts the page cache, which the kernel gives back before it refuses memory:
    // its inactive file pages (memory.stat) are counted as room, as container tools do.
    struct Files {
        std::string limit, usage, stat, inactive;
    };
    std::vector<Files> tries;
    for (const std::string& g : {v2, std::string()}) {
        const std::string d = "/sys/fs/cgroup" + g;
        tries.push_back({d + "/memory.max", d + "/memory.current", d + "/memory.stat", "inactive_file"});
    }
    for (const std::string& g : {v1, std::string()}) {
        const std::string d = "/sys/fs/cgroup/memory" + g;
        tries.push_back({d + "/memory.limit_in_bytes", d + "/memory.usage_in_bytes", d + "/memory.stat", "total_inactive_file"});
    }
    for (const Files& t : tries) {
        const std::uint64_t limit = number_in(t.limit);
        std::uint64_t usage = number_in(t.usage);
        if (limit == unknown || usage == unknown) continue;
        const std::uint64_t cache = stat_value(t.stat, t.inactive);
        if (cache != unknown) usage -= std::min(usage, cache);
        return limit > usage ? limit - usage : 0;
    }
    return unknown;
}

std::uint64_t address_space_room()
{
    rlimit lim{};
    if (::getrlimit(RLIMIT_AS, &lim) != 0 || lim.rlim_cur == RLIM_INFINITY) return unknown;
    const std::uint64_t used = proc_kb("/proc/self/status", "VmSize");
    if (used == unknown) return std::uint64_t(lim.rlim_cur);
    return std::uint64_t(lim.rlim_cur) > used ? std::uint64_t(lim.rlim_cur) - used : 0;
}
}   // namespace

std::uint64_t available_memory()
{
    std::uint64_t room = proc_kb("/proc/meminfo", "MemAvailable");
    room = std::min(room, cgroup_room());
    return std::min(room, address_space_room());
}

std::string byte_text(std::uint64_t bytes)
{
    static const char* unit[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
    double x = double(bytes);
    int u = 0;
    while (x >= 1000 && u < 6) x /= 1000, ++u;
    char s[32];
    if (u == 0)
        std::snprintf(s, sizeof s, "%llu bytes", static_cast<unsigned long long>(bytes));
    else
        std::snprintf(s, sizeof s, x < 10 ? "%.1f %s" : "%.0f %s", x, unit[u]);
    return s;
}

void check_memory(const std::string& source, std::uint64_t bytes, const std::string& what, std::uint64_t available)
{
    if (bytes <= available) return;
    throw InputError(source, "needs " + byte_text(bytes) + " for " + what + ", " + byte_text(available) + " available");
}

}   // namespace homotex
