// Progress reporting for long work (tracking, training).
//
// Library code reports through a Progress callback so it never prints by
// itself; the CLI passes a ProgressBar, tests pass nothing.
#pragma once

#include <functional>
#include <string>

namespace hf {

// Called with (done, total, detail); total may be 0 when unknown.
using Progress = std::function<void(long done, long total, const std::string& detail)>;

// Draws a one-line bar with rate and ETA on stderr when it is a terminal,
// and one line per 10 % otherwise, so CI logs stay short.
class ProgressBar {
public:
    ProgressBar(std::string label, long total, std::string unit = "items");
    void update(long done, const std::string& detail = {});
    void finish(const std::string& summary = {});
    // Adapts this bar to the library's Progress callback.
    Progress callback();

private:
    std::string label_, unit_;
    long total_;
    long done_ = 0;
    int lastDecile_ = -1;
    bool tty_;
    double start_;
    bool finished_ = false;
};

}  // namespace hf
