// The phase file: per-frame phase parameters of one clip (or its mirror), as `mib phases` writes
// them and `mib prepare` reads them. Plain text, so a person can look at it:
//
//   mib-phases 1
//   channels 5
//   fps 30
//   frames 195
//   mirrored 0
//   source dataset-1_walk_normal_001.bvh
//   data
//   p_1 .. p_P f_1 .. f_P a_1 .. a_P b_1 .. b_P      (one line per frame)
//
// p = phase in cycles [0, 1), f = frequency (Hz), a = amplitude, b = offset.
#ifndef MIB_OFFLINE_PHASE_FILE_H_
#define MIB_OFFLINE_PHASE_FILE_H_

#include <string>

#include "mib/core/phase_series.h"

namespace mib {

struct PhaseFile {
  PhaseSeries series;
  bool mirrored = false;
  std::string source;  // file name of the clip the phases belong to
};

// Throws ParseError (file, line, column, what was expected) on malformed content.
PhaseFile parse_phase_file(const std::string& text, const std::string& source_name);
PhaseFile read_phase_file(const std::string& path);
std::string format_phase_file(const PhaseFile& file);
void write_phase_file(const PhaseFile& file, const std::string& path);  // atomic

// The conventional file name of a clip's phases: "<clip stem>.phases" or "<clip
// stem>.mirror.phases".
std::string phase_file_name(const std::string& clip_path, bool mirrored);

}  // namespace mib

#endif  // MIB_OFFLINE_PHASE_FILE_H_
