// The phase plot: a well-formed, self-contained SVG with one row per channel and panel.
#include "mib/offline/phase_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "mib/offline/error.h"

namespace mib {
namespace {

PhaseFile walking_file(int frames, int channels, bool mirrored) {
  PhaseFile file;
  file.mirrored = mirrored;
  file.source = "walk <&> \"test\".bvh";
  file.series.fps = 30.0;
  file.series.resize(frames, channels);
  for (int i = 0; i < frames; ++i) {
    for (int c = 0; c < channels; ++c) {
      file.series.phase(i, c) = wrap_phase(1.1 * i / 30.0 + 0.5 * c);
      file.series.frequency(i, c) = 1.1f;
      // Channel 0 is silent, the others fade in and out.
      file.series.amplitude(i, c) = c == 0 ? 0.0f : static_cast<float>(1.0 + std::sin(i / 20.0));
    }
  }
  return file;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A minimal XML check: every element closes in order, attribute values are quoted, and text holds
// no raw '<' or '&' outside entities. Returns "" when well-formed, else what is wrong.
std::string xml_problem(const std::string& xml) {
  std::vector<std::string> open;
  size_t i = 0;
  if (xml.rfind("<?xml", 0) == 0) i = xml.find("?>") + 2;
  bool root_seen = false;
  while (i < xml.size()) {
    if (xml[i] == '<') {
      const size_t end = xml.find('>', i);
      if (end == std::string::npos) return "unterminated tag";
      const std::string tag = xml.substr(i + 1, end - i - 1);
      if (tag.empty()) return "empty tag";
      if (tag[0] == '/') {
        if (open.empty() || open.back() != tag.substr(1)) return "mismatched </" + tag + ">";
        open.pop_back();
      } else {
        if (open.empty() && root_seen) return "a second root element";
        root_seen = true;
        const std::string name = tag.substr(0, tag.find_first_of(" \n/"));
        if (count(tag, "\"") % 2 != 0) return "unbalanced quotes in <" + name + ">";
        if (tag.back() != '/') open.push_back(name);
      }
      i = end + 1;
    } else {
      if (xml[i] == '&') {
        const size_t semi = xml.find(';', i);
        if (semi == std::string::npos || semi - i > 8) return "a bare '&' in text";
      }
      if (open.empty() && !std::isspace(static_cast<unsigned char>(xml[i]))) {
        return "text outside the root element";
      }
      ++i;
    }
  }
  if (!open.empty()) return "<" + open.back() + "> is never closed";
  return root_seen ? "" : "no root element";
}

TEST(PhasePlot, WritesAWellFormedSvgWithOneRowPerChannel) {
  PhasePlotOptions options;
  options.channel_names = {"Hips", "LeftFoot"};
  options.manifold = true;
  const std::string svg =
      phase_plot_svg({walking_file(120, 3, false), walking_file(90, 3, true)}, options);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  // Self-contained: no links, scripts or external resources.
  EXPECT_EQ(svg.find("href"), std::string::npos);
  EXPECT_EQ(svg.find("<script"), std::string::npos);
  EXPECT_EQ(count(svg, "<g class=\"panel\">"), 2);
  EXPECT_EQ(count(svg, "<g class=\"channel"), 6);
  EXPECT_EQ(count(svg, "<g class=\"channel silent\">"), 2);
  // Labels: the given names, then the default; the source is escaped.
  EXPECT_EQ(count(svg, ">Hips</text>"), 2);
  EXPECT_EQ(count(svg, ">LeftFoot</text>"), 2);
  EXPECT_EQ(count(svg, ">channel 3</text>"), 4);  // the label and the channel number
  EXPECT_NE(svg.find("walk &lt;&amp;&gt; &quot;test&quot;.bvh (mirrored)"), std::string::npos);
  EXPECT_NE(svg.find("<title>Phases of walk &lt;&amp;&gt;"), std::string::npos);
  // Time axis in seconds, the median frequency per row, manifold curves for the non-silent rows.
  EXPECT_NE(svg.find(">0.0 s</text>"), std::string::npos);
  EXPECT_NE(svg.find(">3.5 s</text>"), std::string::npos);
  EXPECT_EQ(count(svg, ">1.10 Hz</text>"), 6);
  EXPECT_EQ(count(svg, "class=\"msin\" points"), 4 + 1);  // + the legend's
  EXPECT_GT(count(svg, "<rect class=\"amp\""), 10);
}

TEST(PhasePlot, SawtoothBreaksAtEveryWrap) {
  PhaseFile file = walking_file(300, 1, false);  // 299 / 30 s at 1.1 Hz: 10 wraps
  const std::string svg = phase_plot_svg({file}, {});
  EXPECT_EQ(count(svg, "<polyline class=\"phase\" points"), 1 + 10 + 1);  // + the legend's
  // No segment of the sawtooth runs backwards in x.
  const std::string start = "<polyline class=\"phase\" points=\"";
  for (size_t at = svg.find(start); at != std::string::npos; at = svg.find(start, at + 1)) {
    const size_t begin = at + start.size();
    std::istringstream points(svg.substr(begin, svg.find('"', begin) - begin));
    double previous = -1.0, x = 0.0, y = 0.0;
    char comma = 0;
    while (points >> x >> comma >> y) {
      EXPECT_EQ(comma, ',');
      EXPECT_GE(x, previous);
      previous = x;
    }
  }
}

TEST(PhasePlot, TimeRangeAndErrors) {
  PhasePlotOptions options;
  options.begin_s = 1.0;
  options.end_s = 2.0;
  const std::string svg = phase_plot_svg({walking_file(120, 2, false)}, options);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find(">1.0 s</text>"), std::string::npos);
  EXPECT_NE(svg.find(">2.0 s</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">3.0 s</text>"), std::string::npos);

  EXPECT_THROW(phase_plot_svg({}, {}), Error);
  EXPECT_THROW(phase_plot_svg({walking_file(0, 2, false)}, {}), Error);
  options.begin_s = 10.0;
  options.end_s = 20.0;
  EXPECT_THROW(phase_plot_svg({walking_file(120, 2, false)}, options), Error);
  // One frame is still a picture.
  EXPECT_EQ(xml_problem(phase_plot_svg({walking_file(1, 2, false)}, {})), "");
}

}  // namespace
}  // namespace mib
