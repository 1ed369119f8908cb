// A picture of phase channels over time, after the paper's Fig. 3: one row per channel, the phase
// as a white sawtooth rising from 0 to 1 each cycle, the amplitude as the opacity of blue bars
// behind it (one bar per frame), optionally the manifold curves a sin(2 pi p) and a cos(2 pi p).
// Several phase files (e.g. a clip and its mirror, or contact and learned phases of one clip) are
// stacked as panels on one time axis, in seconds, so they can be compared frame by frame.
//
// The output is one self-contained SVG document (its own styles, no scripts, no external fonts
// or images); convert it with any SVG renderer (e.g. `rsvg-convert -o out.png out.svg`) where a
// bitmap is needed.
#ifndef MIB_OFFLINE_PHASE_PLOT_H_
#define MIB_OFFLINE_PHASE_PLOT_H_

#include <string>
#include <vector>

#include "mib/offline/phase_file.h"

namespace mib {

struct PhasePlotOptions {
  std::string title;                       // empty: "Phases of <first file's source>"
  std::vector<std::string> channel_names;  // row labels; missing ones read "channel N"
  double begin_s = 0.0;                    // time range shown; end_s <= begin_s: to the end
  double end_s = 0.0;
  bool manifold = false;  // also draw a sin(2 pi p), a cos(2 pi p)
  int width_px = 1100;
};

// The SVG document. Opacity is the amplitude over the panel's largest amplitude in the shown range,
// so the channels of one file compare with each other. Throws Error when there is nothing to draw
// (no files, a file without frames, or a range that holds no frame).
std::string phase_plot_svg(const std::vector<PhaseFile>& files, const PhasePlotOptions& options);

}  // namespace mib

#endif  // MIB_OFFLINE_PHASE_PLOT_H_
