#include "mib/offline/phase_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <string_view>
#include <vector>

#include "mib/offline/error.h"
#include "mib/offline/file_util.h"

namespace mib {
namespace {

constexpr int kMaxChannels = 64;
constexpr long long kMaxFrames = 50'000'000;

// Splits text into lines and whitespace-separated tokens, remembering where each token starts.
class LineReader {
 public:
  LineReader(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  // The tokens of the next line; false at end of text.
  bool next(std::vector<std::string_view>* tokens, std::vector<int>* columns) {
    if (position_ >= text_.size()) return false;
    ++line_;
    size_t end = text_.find('\n', position_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view line = text_.substr(position_, end - position_);
    position_ = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    tokens->clear();
    columns->clear();
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > start) {
        tokens->push_back(line.substr(start, i - start));
        columns->push_back(static_cast<int>(start) + 1);
      }
    }
    return true;
  }

  [[noreturn]] void fail(int column, const std::string& message) const {
    throw ParseError(source_, std::max(line_, 1), column, message);
  }
  // For errors about a missing line: the line after the last one read.
  [[noreturn]] void fail_at_end(const std::string& message) const {
    throw ParseError(source_, line_ + 1, 1, message);
  }
  int line() const { return line_; }

 private:
  std::string_view text_;
  const std::string& source_;
  size_t position_ = 0;
  int line_ = 0;
};

template <typename T>
bool parse_number(std::string_view token, T* out) {
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, *out);
  return result.ec == std::errc() && result.ptr == end;
}

// Reads "KEY VALUE" from the next line.
std::string_view expect_field(LineReader& reader, std::vector<std::string_view>& tokens,
                              std::vector<int>& columns, std::string_view key) {
  const std::string expected = "expected \"" + std::string(key) + " <value>\"";
  if (!reader.next(&tokens, &columns)) reader.fail_at_end(expected + ", found end of file");
  if (tokens.size() < 2 || tokens[0] != key) {
    reader.fail(columns.empty() ? 1 : columns[0],
                expected + (tokens.empty() ? ", found an empty line"
                                           : ", found \"" + std::string(tokens[0]) + "\""));
  }
  if (key != "source" && tokens.size() > 2) reader.fail(columns[2], "unexpected text after value");
  return tokens[1];
}

long long expect_integer(LineReader& reader, std::vector<std::string_view>& tokens,
                         std::vector<int>& columns, std::string_view key, long long low,
                         long long high) {
  const std::string_view value = expect_field(reader, tokens, columns, key);
  long long number = 0;
  if (!parse_number(value, &number) || number < low || number > high) {
    reader.fail(columns[1], "expected an integer from " + std::to_string(low) + " to " +
                                std::to_string(high) + " for " + std::string(key) + ", found \"" +
                                std::string(value) + "\"");
  }
  return number;
}

}  // namespace

PhaseFile parse_phase_file(const std::string& text, const std::string& source_name) {
  LineReader reader(text, source_name);
  std::vector<std::string_view> tokens;
  std::vector<int> columns;
  if (!reader.next(&tokens, &columns) || tokens.size() != 2 || tokens[0] != "mib-phases") {
    reader.fail(1, "expected the header \"mib-phases 1\"");
  }
  if (tokens[1] != "1")
    reader.fail(columns[1],
                "unsupported phase file version \"" + std::string(tokens[1]) + "\", expected 1");
  PhaseFile file;
  const int channels =
      static_cast<int>(expect_integer(reader, tokens, columns, "channels", 1, kMaxChannels));
  double fps = 0.0;
  const std::string_view fps_text = expect_field(reader, tokens, columns, "fps");
  if (!parse_number(fps_text, &fps) || !std::isfinite(fps) || fps <= 0.0) {
    reader.fail(columns[1],
                "expected a positive frame rate, found \"" + std::string(fps_text) + "\"");
  }
  const long long frames = expect_integer(reader, tokens, columns, "frames", 0, kMaxFrames);
  file.mirrored = expect_integer(reader, tokens, columns, "mirrored", 0, 1) == 1;
  expect_field(reader, tokens, columns, "source");
  // The source name is the rest of the line: it may contain spaces.
  file.source =
      std::string(tokens[1].data(), tokens.back().data() + tokens.back().size() - tokens[1].data());
  if (!reader.next(&tokens, &columns) || tokens.size() != 1 || tokens[0] != "data") {
    reader.fail(columns.empty() ? 1 : columns[0], "expected \"data\"");
  }
  file.series.fps = fps;
  // Frames are bounded by the text itself (each needs at least 2 bytes per value).
  if (frames * channels * 8 > static_cast<long long>(text.size())) {
    reader.fail(1, "the header announces " + std::to_string(frames) +
                       " frames, more than the file can hold");
  }
  file.series.resize(static_cast<int>(frames), channels);
  Eigen::MatrixXf* blocks[4] = {&file.series.phase, &file.series.frequency, &file.series.amplitude,
                                &file.series.offset};
  for (int f = 0; f < frames; ++f) {
    if (!reader.next(&tokens, &columns)) {
      reader.fail_at_end("expected " + std::to_string(frames) + " frames, found " +
                         std::to_string(f));
    }
    const int expected = 4 * channels;
    if (static_cast<int>(tokens.size()) != expected) {
      // Point at the first extra value, or just past the last one when values are missing.
      const int column =
          static_cast<int>(tokens.size()) > expected
              ? columns[expected]
              : (tokens.empty() ? 1 : columns.back() + static_cast<int>(tokens.back().size()));
      reader.fail(column, "expected " + std::to_string(expected) + " values on frame " +
                              std::to_string(f + 1) + ", found " + std::to_string(tokens.size()));
    }
    for (int i = 0; i < 4 * channels; ++i) {
      float value = 0.0f;
      if (!parse_number(tokens[i], &value) || !std::isfinite(value)) {
        reader.fail(columns[i],
                    "expected a finite number, found \"" + std::string(tokens[i]) + "\"");
      }
      (*blocks[i / channels])(f, i % channels) = value;
    }
  }
  while (reader.next(&tokens, &columns)) {
    if (!tokens.empty()) {
      reader.fail(columns[0], "expected end of file after " + std::to_string(frames) + " frames");
    }
  }
  return file;
}

PhaseFile read_phase_file(const std::string& path) {
  return parse_phase_file(read_file(path), path);
}

std::string format_phase_file(const PhaseFile& file) {
  const PhaseSeries& s = file.series;
  std::string text = "mib-phases 1\nchannels " + std::to_string(s.num_channels()) + "\n";
  char buffer[64];
  auto append_number = [&](double value) {
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    text.append(buffer, result.ptr);
  };
  text += "fps ";
  append_number(s.fps);
  text += "\nframes " + std::to_string(s.num_frames()) + "\nmirrored " +
          (file.mirrored ? "1" : "0") + "\nsource " + (file.source.empty() ? "-" : file.source) +
          "\ndata\n";
  const Eigen::MatrixXf* blocks[4] = {&s.phase, &s.frequency, &s.amplitude, &s.offset};
  for (int f = 0; f < s.num_frames(); ++f) {
    for (int i = 0; i < 4 * s.num_channels(); ++i) {
      if (i > 0) text += ' ';
      const float value = (*blocks[i / s.num_channels()])(f, i % s.num_channels());
      const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
      text.append(buffer, result.ptr);
    }
    text += '\n';
  }
  return text;
}

void write_phase_file(const PhaseFile& file, const std::string& path) {
  write_file_atomically(path, format_phase_file(file));
}

std::string phase_file_name(const std::string& clip_path, bool mirrored) {
  const std::string stem = std::filesystem::path(clip_path).stem().string();
  return stem + (mirrored ? ".mirror.phases" : ".phases");
}

}  // namespace mib
