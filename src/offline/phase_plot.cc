#include "mib/offline/phase_plot.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "mib/offline/error.h"
#include "mib/offline/xml_escape.h"

namespace mib {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// Layout, in SVG pixels.
constexpr double kLeft = 150.0;      // channel labels
constexpr double kRight = 110.0;     // per-channel frequency and amplitude
constexpr double kTop = 76.0;        // title and legend
constexpr double kHeading = 24.0;    // a panel's file name
constexpr double kRowHeight = 52.0;  // one channel
constexpr double kRowGap = 6.0;
constexpr double kAxis = 34.0;  // time ticks under a panel
constexpr double kPanelGap = 18.0;
constexpr double kPad = 3.0;  // keeps the sawtooth's ends off the row's edges
// Opacity levels: neighbouring frames of equal level share one bar, which keeps long clips small.
constexpr int kOpacityLevels = 48;

std::string num(double value) { return fmt::format("{:.1f}", value); }

// Tick values at 1, 2 or 5 x 10^k steps covering [low, high], about `target` of them.
std::vector<double> time_ticks(double low, double high, int target) {
  std::vector<double> ticks;
  const double span = high - low;
  if (!(span > 0.0)) return ticks;
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  for (double t = std::ceil(low / step - 1e-9) * step; t <= high + 1e-9 * step; t += step) {
    ticks.push_back(std::abs(t) < 1e-12 ? 0.0 : t);
  }
  return ticks;
}

std::string tick_label(double t, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fmt::format("{:.{}f} s", t, decimals);
}

struct Frame {
  int first = 0, last = 0;  // shown frames, inclusive
};

Frame shown_frames(const PhaseSeries& series, double begin_s, double end_s) {
  Frame range;
  range.first = std::max(0, static_cast<int>(std::ceil(begin_s * series.fps - 1e-9)));
  range.last =
      std::min(series.num_frames() - 1, static_cast<int>(std::floor(end_s * series.fps + 1e-9)));
  return range;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

class Canvas {
 public:
  Canvas(double t0, double t1, double width) : t0_(t0), t1_(t1), width_(width) {}
  double x(double t) const { return kLeft + (t - t0_) / (t1_ - t0_) * (width_ - kLeft - kRight); }
  double plot_right() const { return width_ - kRight; }

 private:
  double t0_, t1_, width_;
};

// The sawtooth of one channel: a polyline per cycle, each wrap drawn up to the top edge and
// restarted from the bottom at the interpolated crossing time, so no line cuts across the row.
std::string sawtooth(const PhaseSeries& series, int channel, const Frame& range,
                     const Canvas& canvas, double row_top) {
  const double bottom = row_top + kRowHeight - kPad, height = kRowHeight - 2.0 * kPad;
  auto y = [&](double p) { return bottom - p * height; };
  auto t = [&](double frame) { return frame / series.fps; };
  std::string out;
  std::string points;
  auto flush = [&] {
    if (points.find(' ') != std::string::npos) {
      out += "<polyline class=\"phase\" points=\"" + points + "\"/>\n";
    }
    points.clear();
  };
  auto add = [&](double frame, double p) {
    if (!points.empty()) points += ' ';
    points += num(canvas.x(t(frame))) + "," + num(y(p));
  };
  for (int i = range.first; i <= range.last; ++i) {
    const double p = series.phase(i, channel);
    if (i > range.first) {
      const double previous = series.phase(i - 1, channel);
      const double step = phase_difference(static_cast<float>(previous), static_cast<float>(p));
      const double unwrapped = previous + step;
      if (unwrapped >= 1.0 || unwrapped < 0.0) {
        // Crossing the 0/1 seam forwards (up) or backwards (down).
        const bool up = unwrapped >= 1.0;
        const double edge = up ? 1.0 : 0.0;
        const double fraction = step != 0.0 ? (edge - previous) / step : 0.0;
        add(i - 1 + fraction, edge);
        flush();
        add(i - 1 + fraction, up ? 0.0 : 1.0);
      }
    }
    add(i, p);
  }
  flush();
  return out;
}

std::string amplitude_bars(const PhaseSeries& series, int channel, const Frame& range,
                           const Canvas& canvas, double row_top, double max_amplitude) {
  std::string out;
  auto level = [&](int i) {
    const double a = max_amplitude > 0.0 ? series.amplitude(i, channel) / max_amplitude : 0.0;
    return static_cast<int>(std::lround(std::clamp(a, 0.0, 1.0) * kOpacityLevels));
  };
  for (int start = range.first; start <= range.last;) {
    const int l = level(start);
    int end = start;
    while (end + 1 <= range.last && level(end + 1) == l) ++end;
    if (l > 0) {
      const double x0 = canvas.x(start / series.fps);
      const double x1 = canvas.x((end + 1) / series.fps);
      out += fmt::format(
          "<rect class=\"amp\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" "
          "fill-opacity=\"{:.3f}\"/>\n",
          num(x0), num(row_top), num(std::min(x1, canvas.plot_right()) - x0), num(kRowHeight),
          static_cast<double>(l) / kOpacityLevels);
    }
    start = end + 1;
  }
  return out;
}

std::string manifold_curves(const PhaseSeries& series, int channel, const Frame& range,
                            const Canvas& canvas, double row_top, double max_amplitude) {
  if (!(max_amplitude > 0.0)) return "";
  const double mid = row_top + 0.5 * kRowHeight, half = 0.5 * kRowHeight - kPad;
  std::string sin_points, cos_points;
  for (int i = range.first; i <= range.last; ++i) {
    const double a = series.amplitude(i, channel) / max_amplitude;
    const double angle = kTwoPi * series.phase(i, channel);
    const std::string x = num(canvas.x(i / series.fps));
    sin_points += (i > range.first ? " " : "") + x + "," + num(mid - half * a * std::sin(angle));
    cos_points += (i > range.first ? " " : "") + x + "," + num(mid - half * a * std::cos(angle));
  }
  return "<polyline class=\"msin\" points=\"" + sin_points + "\"/>\n" +
         "<polyline class=\"mcos\" points=\"" + cos_points + "\"/>\n";
}

std::string channel_name(const PhasePlotOptions& options, int channel) {
  if (channel < static_cast<int>(options.channel_names.size()) &&
      !options.channel_names[channel].empty()) {
    return options.channel_names[channel];
  }
  return fmt::format("channel {}", channel + 1);
}

}  // namespace

std::string phase_plot_svg(const std::vector<PhaseFile>& files, const PhasePlotOptions& options) {
  if (files.empty()) throw Error("no phase files to plot");
  double duration = 0.0;
  for (const PhaseFile& file : files) {
    if (file.series.num_frames() == 0 || file.series.num_channels() == 0) {
      throw Error(file.source + ": no phases to plot (no frames or no channels)");
    }
    if (!(file.series.fps > 0.0)) throw Error(file.source + ": the frame rate is not positive");
    duration = std::max(duration, (file.series.num_frames() - 1) / file.series.fps);
  }
  const double t0 = std::max(0.0, options.begin_s);
  const double t1 = options.end_s > options.begin_s ? std::min(options.end_s, duration) : duration;
  std::vector<Frame> ranges;
  for (const PhaseFile& file : files) {
    ranges.push_back(shown_frames(file.series, t0, t1));
    if (ranges.back().first > ranges.back().last) {
      throw Error(
          fmt::format("{}: no frame between {:.3f} s and {:.3f} s (the phases last {:.3f} s)",
                      file.source, t0, options.end_s > options.begin_s ? options.end_s : t1,
                      (file.series.num_frames() - 1) / file.series.fps));
    }
  }
  // A single frame still gets a visible bar: widen a zero-length range by one frame.
  const double t_end = t1 > t0 ? t1 : t0 + 1.0 / files.front().series.fps;

  const double width = std::max(400, options.width_px);
  double height = kTop;
  for (const PhaseFile& file : files) {
    height += kHeading + file.series.num_channels() * (kRowHeight + kRowGap) + kAxis + kPanelGap;
  }
  const Canvas canvas(t0, t_end, width);
  const std::string title =
      options.title.empty() ? "Phases of " + files.front().source : options.title;

  std::string svg;
  svg += fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"Helvetica, Arial, sans-serif\">\n",
      num(width), num(height));
  svg += "<title>" + xml_escape(title) + "</title>\n";
  svg +=
      "<style>\n"
      ".bg{fill:#ffffff}.row{fill:#0b1220}.amp{fill:#3b82f6;shape-rendering:crispEdges}\n"
      ".phase{fill:none;stroke:#ffffff;stroke-width:1.6;stroke-linejoin:round}\n"
      ".silent .phase{stroke-opacity:0.35}\n"
      ".note{font-size:12px;fill:#9ca3af;font-style:italic}\n"
      ".msin{fill:none;stroke:#fbbf24;stroke-width:1.1;opacity:0.9}\n"
      ".mcos{fill:none;stroke:#f472b6;stroke-width:1.1;opacity:0.9}\n"
      ".grid{stroke:#ffffff;stroke-opacity:0.12;stroke-width:1}\n"
      ".tick{stroke:#6b7280;stroke-width:1}\n"
      ".title{font-size:18px;font-weight:bold;fill:#111827}\n"
      ".heading{font-size:13px;fill:#374151}\n"
      ".label{font-size:13px;font-weight:bold;fill:#111827}\n"
      ".sub{font-size:11px;fill:#6b7280}\n"
      ".axis{font-size:11px;fill:#4b5563}\n"
      "</style>\n";
  svg += fmt::format("<rect class=\"bg\" x=\"0\" y=\"0\" width=\"{}\" height=\"{}\"/>\n",
                     num(width), num(height));
  svg += fmt::format("<text class=\"title\" x=\"{}\" y=\"28\">{}</text>\n", num(kLeft),
                     xml_escape(title));
  // Legend.
  double lx = kLeft;
  svg += fmt::format(
      "<g class=\"legend\">\n"
      "<rect class=\"row\" x=\"{0}\" y=\"44\" width=\"26\" height=\"14\"/>"
      "<polyline class=\"phase\" points=\"{0},56 {1},46\"/>"
      "<text class=\"sub\" x=\"{2}\" y=\"55\">phase, 0 to 1 per cycle</text>\n",
      num(lx), num(lx + 26), num(lx + 32));
  lx += 180;
  svg += fmt::format(
      "<rect class=\"row\" x=\"{0}\" y=\"44\" width=\"26\" height=\"14\"/>"
      "<rect class=\"amp\" x=\"{0}\" y=\"44\" width=\"13\" height=\"14\" fill-opacity=\"0.35\"/>"
      "<rect class=\"amp\" x=\"{1}\" y=\"44\" width=\"13\" height=\"14\"/>"
      "<text class=\"sub\" x=\"{2}\" y=\"55\">amplitude (opacity, per panel's largest)</text>\n",
      num(lx), num(lx + 13), num(lx + 32));
  lx += 270;
  if (options.manifold) {
    svg += fmt::format(
        "<polyline class=\"msin\" points=\"{0},51 {1},51\"/>"
        "<text class=\"sub\" x=\"{2}\" y=\"55\">a sin 2&#960;p</text>"
        "<polyline class=\"mcos\" points=\"{3},51 {4},51\"/>"
        "<text class=\"sub\" x=\"{5}\" y=\"55\">a cos 2&#960;p</text>\n",
        num(lx), num(lx + 22), num(lx + 28), num(lx + 100), num(lx + 122), num(lx + 128));
  }
  svg += "</g>\n";

  const std::vector<double> ticks = time_ticks(t0, t_end, 10);
  const double tick_step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
  double y = kTop;
  for (size_t f = 0; f < files.size(); ++f) {
    const PhaseFile& file = files[f];
    const PhaseSeries& series = file.series;
    const Frame& range = ranges[f];
    svg += "<g class=\"panel\">\n";
    svg += fmt::format(
        "<text class=\"heading\" x=\"{}\" y=\"{}\">{}{} &#183; {} frames at {:.4g} fps &#183; {} "
        "channels</text>\n",
        num(kLeft), num(y + 16), xml_escape(file.source), file.mirrored ? " (mirrored)" : "",
        series.num_frames(), series.fps, series.num_channels());
    svg += fmt::format("<text class=\"sub\" x=\"{}\" y=\"{}\">median frequency</text>\n",
                       num(canvas.plot_right() + 10), num(y + 16));
    y += kHeading;
    double max_amplitude = 0.0;
    for (int c = 0; c < series.num_channels(); ++c) {
      for (int i = range.first; i <= range.last; ++i) {
        const double a = series.amplitude(i, c);
        if (std::isfinite(a)) max_amplitude = std::max(max_amplitude, a);
      }
    }
    for (int c = 0; c < series.num_channels(); ++c) {
      std::vector<double> frequencies;
      double channel_max = 0.0;
      for (int i = range.first; i <= range.last; ++i) {
        frequencies.push_back(series.frequency(i, c));
        const double a = series.amplitude(i, c);
        if (std::isfinite(a)) channel_max = std::max(channel_max, a);
      }
      // A channel without amplitude (a sensor that never touches the ground) says so, rather than
      // showing a phase that means nothing.
      const bool silent = !(channel_max > 0.0);
      svg += silent ? "<g class=\"channel silent\">\n" : "<g class=\"channel\">\n";
      svg += fmt::format("<rect class=\"row\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
                         num(kLeft), num(y), num(canvas.plot_right() - kLeft), num(kRowHeight));
      svg += amplitude_bars(series, c, range, canvas, y, max_amplitude);
      for (const double t : ticks) {
        svg += fmt::format("<line class=\"grid\" x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>\n",
                           num(canvas.x(t)), num(y), num(y + kRowHeight));
      }
      if (options.manifold && !silent) {
        svg += manifold_curves(series, c, range, canvas, y, max_amplitude);
      }
      svg += sawtooth(series, c, range, canvas, y);
      if (silent) {
        svg += fmt::format(
            "<text class=\"note\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">amplitude 0: no "
            "signal</text>\n",
            num(0.5 * (kLeft + canvas.plot_right())), num(y + 0.5 * kRowHeight + 4));
      }
      svg += fmt::format(
          "<text class=\"label\" x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n"
          "<text class=\"sub\" x=\"{}\" y=\"{}\" text-anchor=\"end\">channel {}</text>\n",
          num(kLeft - 10), num(y + 0.5 * kRowHeight), xml_escape(channel_name(options, c)),
          num(kLeft - 10), num(y + 0.5 * kRowHeight + 15), c + 1);
      svg += fmt::format("<text class=\"label\" x=\"{}\" y=\"{}\">{:.2f} Hz</text>\n",
                         num(canvas.plot_right() + 10), num(y + 0.5 * kRowHeight),
                         median(frequencies));
      svg +=
          fmt::format("<text class=\"sub\" x=\"{}\" y=\"{}\">max a {:.3g}</text>\n",
                      num(canvas.plot_right() + 10), num(y + 0.5 * kRowHeight + 15), channel_max);
      svg += "</g>\n";
      y += kRowHeight + kRowGap;
    }
    // Time axis.
    for (const double t : ticks) {
      const double x = canvas.x(t);
      svg += fmt::format("<line class=\"tick\" x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>\n",
                         num(x), num(y - kRowGap), num(y));
      svg +=
          fmt::format("<text class=\"axis\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                      num(x), num(y + 12), tick_label(t, tick_step));
    }
    y += kAxis + kPanelGap;
    svg += "</g>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace mib
