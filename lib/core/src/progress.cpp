#include "hierface/core/progress.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>

namespace hf {

namespace {
double nowSeconds()
{
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}
}  // namespace

ProgressBar::ProgressBar(std::string label, long total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total),
      tty_(::isatty(STDERR_FILENO) != 0), start_(nowSeconds())
{
}

void ProgressBar::update(long done, const std::string& detail)
{
    done_ = done;
    const double elapsed = nowSeconds() - start_;
    const double rate = elapsed > 0 ? done / elapsed : 0.0;
    if (tty_) {
        const int width = 30;
        const double frac = total_ > 0 ? double(done) / double(total_) : 0.0;
        const int filled = static_cast<int>(frac * width + 0.5);
        std::string bar(filled, '#');
        bar.resize(width, '.');
        const double eta = rate > 0 && total_ > 0 ? (total_ - done) / rate : 0.0;
        std::fprintf(stderr, "\r%s [%s] %ld/%ld %.1f %s/s ETA %.0fs %s\033[K", label_.c_str(),
                     bar.c_str(), done, total_, rate, unit_.c_str(), eta, detail.c_str());
        std::fflush(stderr);
        return;
    }
    const int decile = total_ > 0 ? static_cast<int>(10 * done / total_) : -1;
    if (decile != lastDecile_) {
        lastDecile_ = decile;
        std::fprintf(stderr, "%s: %ld/%ld (%.1f %s/s) %s\n", label_.c_str(), done, total_, rate,
                     unit_.c_str(), detail.c_str());
    }
}

void ProgressBar::finish(const std::string& summary)
{
    if (finished_) return;
    finished_ = true;
    const double elapsed = nowSeconds() - start_;
    if (tty_) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s: %ld %s in %.1f s%s%s\n", label_.c_str(), done_, unit_.c_str(), elapsed,
                 summary.empty() ? "" : " — ", summary.c_str());
}

Progress ProgressBar::callback()
{
    return [this](long done, long total, const std::string& detail) {
        if (total > 0) total_ = total;
        update(done, detail);
    };
}

}  // namespace hf
