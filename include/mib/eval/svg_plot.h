// Small, dependency-free SVG charts for evaluation reports: a line chart (a metric against the
// transition length, one line per method) and a grouped bar chart (a metric per motion class, one
// bar per method). The output is a complete, self-contained SVG document with its own styles, so
// it renders the same in a browser, on GitHub and in an editor's preview.
#ifndef MIB_EVAL_SVG_PLOT_H_
#define MIB_EVAL_SVG_PLOT_H_

#include <string>
#include <vector>

namespace mib::eval {

struct LineSeries {
  std::string name;
  std::vector<double> x, y;  // same length; non-finite y values leave a gap
  bool dashed = false;       // e.g. a ground-truth reference
};

std::string line_chart_svg(const std::string& title, const std::string& x_label,
                           const std::string& y_label, const std::vector<LineSeries>& series);

struct BarGroup {
  std::string label;           // e.g. the motion class
  std::vector<double> values;  // one per series; non-finite values draw no bar
};

std::string bar_chart_svg(const std::string& title, const std::string& y_label,
                          const std::vector<std::string>& series_names,
                          const std::vector<BarGroup>& groups);

// "Nice" axis ticks (1, 2, 5 x 10^k steps) covering [low, high], about `target` of them.
std::vector<double> nice_ticks(double low, double high, int target = 5);

}  // namespace mib::eval

#endif  // MIB_EVAL_SVG_PLOT_H_
