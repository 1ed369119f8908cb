#include "mib/offline/phase_file.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mib/offline/error.h"

namespace mib {
namespace {

PhaseFile sample_file() {
  PhaseFile file;
  file.source = "walk 01.bvh";
  file.mirrored = true;
  file.series.fps = 30.0;
  file.series.resize(4, 2);
  for (int f = 0; f < 4; ++f) {
    for (int c = 0; c < 2; ++c) {
      file.series.phase(f, c) = wrap_phase(0.1 * f + 0.3 * c);
      file.series.frequency(f, c) = 1.5f + static_cast<float>(c);
      file.series.amplitude(f, c) = 0.25f * static_cast<float>(f + 1);
      file.series.offset(f, c) = -0.125f;
    }
  }
  return file;
}

std::string error_of(const std::string& text) {
  try {
    parse_phase_file(text, "p.phases");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PhaseFile, RoundTripsExactly) {
  const PhaseFile file = sample_file();
  const PhaseFile back = parse_phase_file(format_phase_file(file), "p.phases");
  EXPECT_EQ(back.source, "walk 01.bvh");
  EXPECT_TRUE(back.mirrored);
  EXPECT_EQ(back.series.fps, 30.0);
  EXPECT_EQ(back.series.phase, file.series.phase);
  EXPECT_EQ(back.series.frequency, file.series.frequency);
  EXPECT_EQ(back.series.amplitude, file.series.amplitude);
  EXPECT_EQ(back.series.offset, file.series.offset);
}

TEST(PhaseFile, RejectsMalformedContent) {
  const std::string good = format_phase_file(sample_file());
  EXPECT_EQ(error_of(""), "p.phases:1:1: expected the header \"mib-phases 1\"");
  EXPECT_EQ(error_of("mib-phases 2\n"),
            "p.phases:1:12: unsupported phase file version \"2\", expected 1");
  std::string text = good;
  text.replace(text.find("channels 2"), 10, "channels x");
  EXPECT_EQ(error_of(text),
            "p.phases:2:10: expected an integer from 1 to 64 for channels, found \"x\"");
  text = good;
  text.replace(text.find("fps 30"), 6, "fps -1");
  EXPECT_EQ(error_of(text), "p.phases:3:5: expected a positive frame rate, found \"-1\"");
  text = good.substr(0, good.rfind('\n', good.size() - 2) + 1);  // drop the last frame
  EXPECT_EQ(error_of(text), "p.phases:11:1: expected 4 frames, found 3");
  text = good;
  text.insert(text.find("\n", text.find("data\n") + 5), " 7");
  EXPECT_EQ(error_of(text), "p.phases:8:39: expected 8 values on frame 1, found 9");
  text = good;
  text.replace(text.find("data\n") + 5, 1, "nan");
  EXPECT_NE(error_of(text).find("p.phases:8:1: expected a finite number, found \"nan"),
            std::string::npos);
  EXPECT_EQ(error_of(good + "1 2\n"), "p.phases:12:1: expected end of file after 4 frames");
}

TEST(PhaseFile, FileNames) {
  EXPECT_EQ(phase_file_name("/data/x/walk_001.bvh", false), "walk_001.phases");
  EXPECT_EQ(phase_file_name("walk_001.bvh", true), "walk_001.mirror.phases");
}

TEST(PhaseSeries, SamplesInsideAndContinuesOutside) {
  PhaseSeries s;
  s.fps = 10.0;
  s.resize(5, 1);
  for (int f = 0; f < 5; ++f) {
    s.phase(f, 0) = wrap_phase(0.2 * f);  // 2 Hz at 10 fps
    s.frequency(f, 0) = 2.0f;
    s.amplitude(f, 0) = static_cast<float>(f);
  }
  EXPECT_FLOAT_EQ(phase_sample(s, 2, 0).phase, 0.4f);
  // Beyond the end the phase keeps advancing at 2 Hz; the amplitude is reflected.
  EXPECT_NEAR(phase_sample(s, 6, 0).phase, wrap_phase(0.8 + 0.4), 1e-6);
  EXPECT_FLOAT_EQ(phase_sample(s, 6, 0).amplitude, 2.0f);
  EXPECT_NEAR(phase_sample(s, -1, 0).phase, 0.8, 1e-6);
  float manifold[2];
  phase_manifold(s, 1, manifold);
  EXPECT_NEAR(manifold[0], std::sin(2 * 3.14159265 * 0.2), 1e-5);
  EXPECT_NEAR(manifold[1], std::cos(2 * 3.14159265 * 0.2), 1e-5);
  EXPECT_NEAR(phase_difference(0.9f, 0.1f), 0.2f, 1e-6);
  EXPECT_NEAR(phase_difference(0.1f, 0.9f), -0.2f, 1e-6);
  EXPECT_FLOAT_EQ(phase_difference(0.0f, 0.5f), 0.5f);
}

}  // namespace
}  // namespace mib
