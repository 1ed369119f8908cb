#include "mib/eval/svg_plot.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "mib/offline/xml_escape.h"

namespace mib::eval {
namespace {

// Okabe-Ito: distinguishable with the common colour-vision deficiencies.
constexpr const char* kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                    "#E69F00", "#56B4E9", "#7F7F7F", "#000000"};

const char* colour(size_t index) {
  return kPalette[index % (sizeof(kPalette) / sizeof(*kPalette))];
}

std::string tick_label(double value) {
  if (std::abs(value) < 1e-12) return "0";
  return fmt::format("{:.4g}", value);
}

std::string header(double width, double height, const std::string& title) {
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
      "<title>{2}</title>\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{3}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" "
      "font-weight=\"bold\">{2}</text>\n",
      width, height, xml_escape(title), width / 2);
}

struct Range {
  double low = 0.0;
  double high = 1.0;
};

// The value range of all finite values, from zero unless something is negative.
Range value_range(const std::vector<double>& values) {
  double low = 0.0;
  double high = -std::numeric_limits<double>::infinity();
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    low = std::min(low, v);
    high = std::max(high, v);
  }
  if (!std::isfinite(high) || high <= low) high = low + 1.0;
  return {low, high};
}

// Draws the y axis with grid lines; returns the ticks' span as the plotted range.
Range y_axis(std::string* svg, const Range& data, double left, double right, double top,
             double bottom, const std::string& label) {
  const std::vector<double> ticks = nice_ticks(data.low, data.high);
  const Range range{std::min(ticks.front(), data.low), std::max(ticks.back(), data.high)};
  for (const double tick : ticks) {
    const double y = bottom - (tick - range.low) / (range.high - range.low) * (bottom - top);
    *svg += fmt::format(
        "<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"#e0e0e0\"/>\n"
        "<text x=\"{3}\" y=\"{4:.1f}\" text-anchor=\"end\">{5}</text>\n",
        left, y, right, left - 6, y + 4, tick_label(tick));
  }
  *svg += fmt::format(
      "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#333\"/>\n"
      "<line x1=\"{0}\" y1=\"{2}\" x2=\"{3}\" y2=\"{2}\" stroke=\"#333\"/>\n"
      "<text transform=\"translate({6:.1f} {4:.1f}) rotate(-90)\" "
      "text-anchor=\"middle\">{5}</text>\n",
      left, top, bottom, right, (top + bottom) / 2, xml_escape(label), left - 54);
  return range;
}

void legend(std::string* svg, const std::vector<std::string>& names,
            const std::vector<bool>& dashed, double x, double y) {
  for (size_t i = 0; i < names.size(); ++i) {
    const double row = y + 20.0 * static_cast<double>(i);
    *svg += fmt::format(
        "<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"{3}\" "
        "stroke-width=\"3\"{4}/>\n<text x=\"{5}\" y=\"{6:.1f}\">{7}</text>\n",
        x, row, x + 22, colour(i), dashed[i] ? " stroke-dasharray=\"5 3\"" : "", x + 28, row + 4,
        xml_escape(names[i]));
  }
}

}  // namespace

std::vector<double> nice_ticks(double low, double high, int target) {
  if (!(high > low)) high = low + 1.0;
  const double raw = (high - low) / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double factor : {1.0, 2.0, 5.0, 10.0}) {
    step = factor * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  const double first = std::floor(low / step) * step;
  for (int i = 0; i <= 50; ++i) {
    const double t = first + i * step;  // not accumulated: no drift
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
    if (t >= high - step * 1e-9) break;
  }
  return ticks;
}

std::string line_chart_svg(const std::string& title, const std::string& x_label,
                           const std::string& y_label, const std::vector<LineSeries>& series) {
  const double width = 680;
  const double height = 400;
  const double left = 70;
  const double right = width - 190;
  const double top = 40;
  const double bottom = height - 50;
  std::vector<double> xs;
  std::vector<double> ys;
  for (const LineSeries& s : series) {
    xs.insert(xs.end(), s.x.begin(), s.x.end());
    ys.insert(ys.end(), s.y.begin(), s.y.end());
  }
  double x_low = xs.empty() ? 0.0 : *std::min_element(xs.begin(), xs.end());
  double x_high = xs.empty() ? 1.0 : *std::max_element(xs.begin(), xs.end());
  if (!(x_high > x_low)) {
    x_low -= 1.0;
    x_high += 1.0;
  }
  auto px = [&](double x) {
    return left + 20 + (x - x_low) / (x_high - x_low) * (right - left - 40);
  };

  std::string svg = header(width, height, title);
  const Range range = y_axis(&svg, value_range(ys), left, right, top, bottom, y_label);
  auto py = [&](double y) {
    return bottom - (y - range.low) / (range.high - range.low) * (bottom - top);
  };
  std::vector<double> x_ticks(xs);
  std::sort(x_ticks.begin(), x_ticks.end());
  x_ticks.erase(std::unique(x_ticks.begin(), x_ticks.end()), x_ticks.end());
  for (const double x : x_ticks) {
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(x),
                       bottom + 18, tick_label(x));
  }
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                     (left + right) / 2, bottom + 40, xml_escape(x_label));
  std::vector<std::string> names;
  std::vector<bool> dashed;
  for (size_t i = 0; i < series.size(); ++i) {
    const LineSeries& s = series[i];
    names.push_back(s.name);
    dashed.push_back(s.dashed);
    std::string path;
    bool pen_down = false;
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!std::isfinite(s.y[k])) {
        pen_down = false;
        continue;
      }
      path += fmt::format("{}{:.1f},{:.1f} ", pen_down ? "L" : "M", px(s.x[k]), py(s.y[k]));
      pen_down = true;
    }
    svg += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2.5\"{}/>\n",
                       path, colour(i), s.dashed ? " stroke-dasharray=\"5 3\"" : "");
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!std::isfinite(s.y[k])) continue;
      svg += fmt::format(
          "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3.5\" fill=\"{}\"><title>{}: {} at {}</title>"
          "</circle>\n",
          px(s.x[k]), py(s.y[k]), colour(i), xml_escape(s.name), tick_label(s.y[k]),
          tick_label(s.x[k]));
    }
  }
  legend(&svg, names, dashed, right + 20, top + 10);
  svg += "</svg>\n";
  return svg;
}

std::string bar_chart_svg(const std::string& title, const std::string& y_label,
                          const std::vector<std::string>& series_names,
                          const std::vector<BarGroup>& groups) {
  const double series_count = static_cast<double>(std::max<size_t>(1, series_names.size()));
  const double group_count = static_cast<double>(std::max<size_t>(1, groups.size()));
  const double gap = 18;
  // Labels are drawn rotated by 40 degrees, ending under their group: the first one reaches about
  // 5 px per character to the left of it.
  size_t longest = 0;
  for (const BarGroup& group : groups) longest = std::max(longest, group.label.size());
  const double left = std::max(70.0, 5.0 * static_cast<double>(longest));
  // At least 14 px per bar; wider bars (up to 28 px) while the plot is narrower than 420 px.
  const double plot_width = std::max(420.0, group_count * (series_count * 14 + gap));
  const double group_width = plot_width / group_count;
  const double bar = std::min(28.0, (group_width - gap) / series_count);
  const double right = left + plot_width;
  const double width = right + 190;
  const double top = 40;
  const double height = 460;
  const double bottom = height - 120;
  std::vector<double> values;
  for (const BarGroup& group : groups)
    values.insert(values.end(), group.values.begin(), group.values.end());

  std::string svg = header(width, height, title);
  const Range range = y_axis(&svg, value_range(values), left, right, top, bottom, y_label);
  auto py = [&](double y) {
    return bottom - (y - range.low) / (range.high - range.low) * (bottom - top);
  };
  for (size_t g = 0; g < groups.size(); ++g) {
    const double x0 =
        left + group_width * static_cast<double>(g) + (group_width - bar * series_count) / 2;
    for (size_t i = 0; i < groups[g].values.size(); ++i) {
      const double v = groups[g].values[i];
      if (!std::isfinite(v)) continue;
      const double y = py(std::max(v, range.low));
      const double base = py(std::max(0.0, range.low));
      svg += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\">"
          "<title>{} / {}: {}</title></rect>\n",
          x0 + bar * static_cast<double>(i), std::min(y, base), bar - 2, std::abs(base - y),
          colour(i), xml_escape(groups[g].label),
          xml_escape(i < series_names.size() ? series_names[i] : ""), tick_label(v));
    }
    const double centre = x0 + bar * series_count / 2;
    svg += fmt::format(
        "<text transform=\"translate({:.1f} {}) rotate(-40)\" text-anchor=\"end\">{}</text>\n",
        centre, bottom + 14, xml_escape(groups[g].label));
  }
  legend(&svg, series_names, std::vector<bool>(series_names.size(), false), right + 20, top + 10);
  svg += "</svg>\n";
  return svg;
}

}  // namespace mib::eval
