// The human-readable report of an evaluation: a markdown file with a table per metric (methods x
// transition lengths, the ground truth's value beside metrics that have one), a per-class
// breakdown at one transition length, and SVG figures written next to it (svg_plot.h):
//   {stem}-{metric}.svg          the metric against the transition length, a line per method;
//   {stem}-classes-{metric}.svg  the metric per motion class, a bar per method.
// The markdown links the figures by relative path, so the folder can be moved or published as is.
#ifndef MIB_EVAL_REPORT_H_
#define MIB_EVAL_REPORT_H_

#include <string>
#include <vector>

#include "mib/eval/results.h"

namespace mib::eval {

struct ReportOptions {
  std::string command;   // the command line that produced the results, quoted in the report
  int class_length = 0;  // length of the per-class breakdown; 0: 30 if evaluated, else the longest
};

// The transition length the per-class breakdown uses.
int class_breakdown_length(const EvalResults& results, const ReportOptions& options);

// The markdown text; figures are referenced as `{figure_stem}-{metric}.svg`.
std::string format_report_markdown(const EvalResults& results, const std::string& figure_stem,
                                   const ReportOptions& options = {});

// Writes the markdown to `path` and the figures beside it (each atomically); returns every path
// written, the markdown first. Throws mib::Error on failure.
std::vector<std::string> write_report(const EvalResults& results, const std::string& path,
                                      const ReportOptions& options = {});

}  // namespace mib::eval

#endif  // MIB_EVAL_REPORT_H_
