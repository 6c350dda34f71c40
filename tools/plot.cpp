#include "plot.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace hf::cli::plot {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.4, kLabelScale = 0.45, kTitleScale = 0.5;
const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225);

struct Range {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    void add(double v)
    {
        if (!std::isfinite(v)) return;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    // A usable range: the data's, padded by `pad` of its width, or ±1
    // around a constant value, or [0, 1] without data.
    void finish(double pad)
    {
        if (!(lo <= hi)) {
            lo = 0;
            hi = 1;
        } else if (hi - lo < 1e-12 * std::max(1.0, std::abs(lo))) {
            lo -= 1;
            hi += 1;
        } else {
            const double w = hi - lo;
            lo -= pad * w;
            hi += pad * w;
        }
    }
};

std::string tickText(double v, double step)
{
    // Enough decimals to tell neighbouring ticks apart, no more.
    const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 6), std::abs(v) < step * 1e-6 ? 0.0 : v);
    return buf;
}

void drawMarker(cv::Mat& img, cv::Point p, MarkerShape shape, int s, const cv::Scalar& colour)
{
    switch (shape) {
    case MarkerShape::Circle:
        cv::circle(img, p, s, colour, cv::FILLED, cv::LINE_AA);
        break;
    case MarkerShape::Triangle:
    case MarkerShape::InvertedTriangle: {
        const int d = shape == MarkerShape::Triangle ? -1 : 1;
        const std::vector<cv::Point> tri{{p.x, p.y + d * s}, {p.x - s, p.y - d * s}, {p.x + s, p.y - d * s}};
        cv::fillConvexPoly(img, tri, colour, cv::LINE_AA);
        break;
    }
    case MarkerShape::Cross:
        cv::line(img, {p.x - s, p.y - s}, {p.x + s, p.y + s}, colour, 2, cv::LINE_AA);
        cv::line(img, {p.x - s, p.y + s}, {p.x + s, p.y - s}, colour, 2, cv::LINE_AA);
        break;
    }
}

void dashedLine(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour)
{
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const int dash = 6;
    for (double t = 0; t < len; t += 2 * dash) {
        const double t1 = std::min(len, t + dash);
        const cv::Point p(static_cast<int>(a.x + (b.x - a.x) * t / len), static_cast<int>(a.y + (b.y - a.y) * t / len));
        const cv::Point q(static_cast<int>(a.x + (b.x - a.x) * t1 / len), static_cast<int>(a.y + (b.y - a.y) * t1 / len));
        cv::line(img, p, q, colour, 1, cv::LINE_AA);
    }
}

}  // namespace

cv::Scalar paletteColour(int i)
{
    // Tableau-like colours (BGR), distinct in print and for most colour-blind readers.
    static const cv::Scalar kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                                          {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {34, 189, 188}};
    const int n = static_cast<int>(sizeof kPalette / sizeof kPalette[0]);
    return kPalette[((i % n) + n) % n];
}

std::vector<double> niceTicks(double lo, double hi, int target)
{
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi) || target < 1)
        throw InvalidArgument("plot ticks need a finite range lo < hi and at least one step.");
    const double raw = (hi - lo) / target;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (const double m : {1.0, 2.0, 5.0, 10.0}) {
        step = m * mag;
        if (step >= raw) break;
    }
    std::vector<double> t;
    for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) t.push_back(v);
    return t;
}

cv::Mat draw(const Axes& axes, cv::Size size)
{
    if (size.width < 160 || size.height < 120)
        throw InvalidArgument("plot size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                              " is too small (at least 160x120).");
    Range xr, yr;
    for (const auto& l : axes.lines) {
        for (size_t k = 0; k < l.x.size() && k < l.y.size(); ++k) {
            if (!std::isfinite(l.y[k])) continue;
            xr.add(l.x[k]);
            yr.add(l.y[k]);
        }
    }
    for (const auto& m : axes.markers) {
        for (double v : m.x) xr.add(v);
        for (double v : m.y) yr.add(v);
    }
    for (const auto& h : axes.hlines) yr.add(h.y);
    xr.finish(0.0);
    yr.finish(0.06);
    if (axes.xMin < axes.xMax) xr.lo = axes.xMin, xr.hi = axes.xMax;
    if (axes.yMin < axes.yMax) yr.lo = axes.yMin, yr.hi = axes.yMax;

    cv::Mat img(size, CV_8UC3, cv::Scalar::all(255));
    const int left = 62, right = 14, top = axes.title.empty() ? 12 : 28, bottom = 42;
    const cv::Rect area(left, top, size.width - left - right, size.height - top - bottom);
    const auto px = [&](double x) { return area.x + static_cast<int>(std::lround((x - xr.lo) / (xr.hi - xr.lo) * area.width)); };
    const auto py = [&](double y) {
        return area.y + area.height - static_cast<int>(std::lround((y - yr.lo) / (yr.hi - yr.lo) * area.height));
    };

    // Grid and ticks first, so the data is drawn over them.
    const std::vector<double> xt = niceTicks(xr.lo, xr.hi, std::max(2, area.width / 90));
    const std::vector<double> yt = niceTicks(yr.lo, yr.hi, std::max(3, area.height / 30));
    const double xs = xt.size() > 1 ? xt[1] - xt[0] : xr.hi - xr.lo, ys = yt.size() > 1 ? yt[1] - yt[0] : yr.hi - yr.lo;
    int base = 0;
    for (double v : xt) {
        const int x = px(v);
        cv::line(img, {x, area.y}, {x, area.y + area.height}, kGrid, 1);
        cv::line(img, {x, area.y + area.height}, {x, area.y + area.height + 4}, kInk, 1);
        const std::string s = tickText(v, xs);
        const cv::Size ts = cv::getTextSize(s, kFont, kTickScale, 1, &base);
        cv::putText(img, s, {x - ts.width / 2, area.y + area.height + 8 + ts.height}, kFont, kTickScale, kInk, 1, cv::LINE_AA);
    }
    for (double v : yt) {
        const int y = py(v);
        cv::line(img, {area.x, y}, {area.x + area.width, y}, kGrid, 1);
        cv::line(img, {area.x - 4, y}, {area.x, y}, kInk, 1);
        const std::string s = tickText(v, ys);
        const cv::Size ts = cv::getTextSize(s, kFont, kTickScale, 1, &base);
        cv::putText(img, s, {area.x - 7 - ts.width, y + ts.height / 2}, kFont, kTickScale, kInk, 1, cv::LINE_AA);
    }

    // Data, clipped to the axes.
    cv::Mat inner = img(area);
    const cv::Point o(area.x, area.y);
    for (const auto& h : axes.hlines) dashedLine(inner, cv::Point(px(xr.lo), py(h.y)) - o, cv::Point(px(xr.hi), py(h.y)) - o, h.colour);
    for (const auto& l : axes.lines) {
        std::vector<cv::Point> run;
        const auto flush = [&] {
            if (run.size() >= 2) cv::polylines(inner, run, false, l.colour, l.thickness, cv::LINE_AA);
            run.clear();
        };
        for (size_t k = 0; k < l.x.size() && k < l.y.size(); ++k) {
            if (!std::isfinite(l.y[k]) || !std::isfinite(l.x[k])) {
                flush();
                continue;
            }
            run.push_back(cv::Point(px(l.x[k]), py(l.y[k])) - o);
        }
        flush();
    }
    for (const auto& m : axes.markers)
        for (size_t k = 0; k < m.x.size() && k < m.y.size(); ++k)
            drawMarker(inner, cv::Point(px(m.x[k]), py(m.y[k])) - o, m.shape, m.size, m.colour);
    cv::rectangle(img, area, kInk, 1);

    // Labels.
    if (!axes.title.empty()) {
        const cv::Size ts = cv::getTextSize(axes.title, kFont, kTitleScale, 1, &base);
        cv::putText(img, axes.title, {area.x + (area.width - ts.width) / 2, 8 + ts.height}, kFont, kTitleScale, kInk, 1, cv::LINE_AA);
    }
    if (!axes.xLabel.empty()) {
        const cv::Size ts = cv::getTextSize(axes.xLabel, kFont, kLabelScale, 1, &base);
        cv::putText(img, axes.xLabel, {area.x + (area.width - ts.width) / 2, size.height - 6}, kFont, kLabelScale, kInk, 1,
                    cv::LINE_AA);
    }
    if (!axes.yLabel.empty()) {
        // Vertical text: draw horizontally on a strip, then rotate it.
        const cv::Size ts = cv::getTextSize(axes.yLabel, kFont, kLabelScale, 1, &base);
        cv::Mat strip(ts.height + base + 4, ts.width + 4, CV_8UC3, cv::Scalar::all(255));
        cv::putText(strip, axes.yLabel, {2, ts.height + 2}, kFont, kLabelScale, kInk, 1, cv::LINE_AA);
        cv::Mat rot;
        cv::rotate(strip, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
        const int y0 = std::max(0, area.y + (area.height - rot.rows) / 2);
        const cv::Rect dst(2, y0, std::min(rot.cols, left - 2), std::min(rot.rows, size.height - y0));
        rot(cv::Rect(0, 0, dst.width, dst.height)).copyTo(img(dst));
    }

    // Legend in the top right corner of the axes.
    struct Entry {
        std::string label;
        cv::Scalar colour;
        int kind;  // 0 line, 1 marker, 2 dashed
        MarkerShape shape;
    };
    std::vector<Entry> entries;
    for (const auto& l : axes.lines)
        if (!l.label.empty()) entries.push_back({l.label, l.colour, 0, MarkerShape::Circle});
    for (const auto& m : axes.markers)
        if (!m.label.empty()) entries.push_back({m.label, m.colour, 1, m.shape});
    for (const auto& h : axes.hlines)
        if (!h.label.empty()) entries.push_back({h.label, h.colour, 2, MarkerShape::Circle});
    if (!entries.empty()) {
        int w = 0;
        const int rowH = 16;
        for (const auto& e : entries) w = std::max(w, cv::getTextSize(e.label, kFont, kTickScale, 1, &base).width);
        const cv::Size bs(w + 36, rowH * static_cast<int>(entries.size()) + 6);
        // The corner of the axes that hides the fewest data points.
        const cv::Rect corners[] = {{area.x + area.width - bs.width - 4, area.y + 4, bs.width, bs.height},
                                    {area.x + 4, area.y + 4, bs.width, bs.height},
                                    {area.x + area.width - bs.width - 4, area.y + area.height - bs.height - 4, bs.width, bs.height},
                                    {area.x + 4, area.y + area.height - bs.height - 4, bs.width, bs.height}};
        cv::Rect box = corners[0];
        size_t fewest = std::numeric_limits<size_t>::max();
        for (const cv::Rect& r : corners) {
            size_t hidden = 0;
            for (const auto& l : axes.lines)
                for (size_t k = 0; k < l.x.size() && k < l.y.size(); ++k)
                    if (std::isfinite(l.y[k]) && r.contains({px(l.x[k]), py(l.y[k])})) ++hidden;
            for (const auto& m : axes.markers)
                for (size_t k = 0; k < m.x.size() && k < m.y.size(); ++k)
                    if (r.contains({px(m.x[k]), py(m.y[k])})) hidden += 10;
            if (hidden < fewest) fewest = hidden, box = r;
        }
        if (box.x > area.x && box.y + box.height <= area.y + area.height) {
            img(box).setTo(cv::Scalar::all(255));
            cv::rectangle(img, box, kGrid, 1);
            for (size_t k = 0; k < entries.size(); ++k) {
                const auto& e = entries[k];
                const int y = box.y + 4 + rowH * static_cast<int>(k) + rowH / 2;
                const cv::Point a(box.x + 5, y), b(box.x + 25, y);
                if (e.kind == 0) cv::line(img, a, b, e.colour, 2, cv::LINE_AA);
                else if (e.kind == 1) drawMarker(img, (a + b) / 2, e.shape, 4, e.colour);
                else dashedLine(img, a, b, e.colour);
                cv::putText(img, e.label, {box.x + 31, y + 4}, kFont, kTickScale, kInk, 1, cv::LINE_AA);
            }
        }
    }
    return img;
}

cv::Mat stack(const std::vector<cv::Mat>& images)
{
    if (images.empty()) throw InvalidArgument("nothing to stack: no plot images.");
    int w = 0, h = 0;
    for (const auto& im : images) {
        if (im.type() != CV_8UC3) throw InvalidArgument("stacked plot images must be CV_8UC3.");
        w = std::max(w, im.cols);
        h += im.rows;
    }
    cv::Mat out(h, w, CV_8UC3, cv::Scalar::all(255));
    int y = 0;
    for (const auto& im : images) {
        im.copyTo(out(cv::Rect(0, y, im.cols, im.rows)));
        y += im.rows;
    }
    return out;
}

void prepareOutputDir(const std::string& dir)
{
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !isWritableDir(dir))
        throw IoError(dir + ": cannot create or write the output folder" + (ec ? " (" + ec.message() + ")" : "") + ".");
}

std::string htmlEscape(const std::string& text)
{
    std::string s;
    s.reserve(text.size());
    for (const char ch : text) {
        switch (ch) {
        case '&': s += "&amp;"; break;
        case '<': s += "&lt;"; break;
        case '>': s += "&gt;"; break;
        case '"': s += "&quot;"; break;
        default: s += ch;
        }
    }
    return s;
}

}  // namespace hf::cli::plot
