// A progress bar on stderr for work that takes more than a second: drawn only on a terminal, so
// logs and pipes see nothing but the tool's own lines, and at most ten times a second however
// often it is told.
#pragma once

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <unistd.h>

namespace homotex::cli {

class Progress {
public:
    explicit Progress(std::string stage) : stage_(std::move(stage)), start_(std::chrono::steady_clock::now()), tty_(::isatty(2)) {}
    ~Progress() { finish(); }

    void update(double fraction)
    {
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        if (!tty_ || t < 1.0 || (drawn_ && t - last_ < 0.1 && fraction < 1)) return;
        last_ = t;
        const int width = 30, filled = int(fraction * width + 0.5);
        const double eta = fraction > 0.01 ? t * (1 - fraction) / fraction : 0;
        std::fprintf(stderr, "\r%-10s [%.*s%*s] %3d%% ETA %.0fs ", stage_.c_str(), filled, "##############################", width - filled, "",
                     int(fraction * 100 + 0.5), eta);
        std::fflush(stderr);
        drawn_ = true;
    }
    void finish()
    {
        if (drawn_) std::fprintf(stderr, "\r%*s\r", 60, "");
        drawn_ = false;
    }
    double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

private:
    std::string stage_;
    std::chrono::steady_clock::time_point start_;
    bool tty_;
    bool drawn_ = false;
    double last_ = 0;   // seconds in when it was last drawn
};

// One bar at a time for a sequence of named stages (the pipeline's progress callback): a stage's
// first report ends the previous stage's bar.
class ProgressBars {
public:
    void update(const std::string& stage, double fraction)
    {
        if (!bar_ || stage != stage_) {
            bar_.reset();
            bar_ = std::make_unique<Progress>(stage);
            stage_ = stage;
        }
        bar_->update(fraction);
    }
    void done() { bar_.reset(); }

private:
    std::string stage_;
    std::unique_ptr<Progress> bar_;
};

}   // namespace homotex::cli
