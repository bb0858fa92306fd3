#include "core/volume.h"

#include <algorithm>
#include <cmath>

namespace homotex {

VolumeStats volume_stats(const Volume& v, const std::vector<double>& percents)
{
    VolumeStats s;
    if (v.data.empty()) return s;
    auto [mn, mx] = std::minmax_element(v.data.begin(), v.data.end());
    s.min = *mn;
    s.max = *mx;
    double sum = 0;
    for (float x : v.data) sum += x;
    s.mean = sum / double(v.data.size());

    std::vector<float> sorted = v.data;
    for (double p : percents) {
        std::size_t k = std::size_t(std::llround(p / 100.0 * double(sorted.size() - 1)));
        std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
        s.percentiles.emplace_back(p, sorted[k]);
    }

    // Otsu's threshold: the split of the histogram that maximises the between-class variance.
    constexpr int bins = 1024;
    s.suggested_iso = s.min;
    if (s.max > s.min) {
        std::vector<double> hist(bins, 0.0);
        const double scale = bins / (double(s.max) - double(s.min));
        for (float x : v.data) hist[std::min(bins - 1, int((double(x) - s.min) * scale))] += 1;
        double total = double(v.data.size()), sum_all = 0;
        for (int b = 0; b < bins; ++b) sum_all += b * hist[b];
        double w0 = 0, sum0 = 0, best = -1;
        int best_b = 0;
        for (int b = 0; b < bins - 1; ++b) {
            w0 += hist[b];
            sum0 += b * hist[b];
            double w1 = total - w0;
            if (w0 == 0 || w1 == 0) continue;
            double m0 = sum0 / w0, m1 = (sum_all - sum0) / w1;
            double between = w0 * w1 * (m0 - m1) * (m0 - m1);
            if (between > best) best = between, best_b = b;
        }
        s.suggested_iso = float(s.min + (best_b + 1) / scale);
    }
    return s;
}

}  // namespace homotex
