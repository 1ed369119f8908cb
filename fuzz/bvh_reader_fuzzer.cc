// libFuzzer target for the BVH reader, and through it the writer.
//
// Any input may be rejected with mib::Error; nothing else may escape, and the sanitizers turn
// memory errors and undefined behaviour into crashes. An input that parses must give a valid clip
// that the writer accepts, and the written text must read back with the same skeleton, frame count
// and frame time.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "mib/offline/bvh.h"
#include "mib/offline/error.h"

namespace {

[[noreturn]] void violated(const char* what) {
  std::fprintf(stderr, "bvh_reader_fuzzer: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // Tighter limits than the defaults keep each run small; the checks are the same code.
  mib::BvhReadOptions options;
  options.max_joints = 512;
  options.max_frames = 100'000;
  options.max_values = 1'000'000;
  mib::Clip clip;
  try {
    clip = mib::parse_bvh(text, "fuzz", options);
  } catch (const mib::Error&) {
    return 0;
  }
  if (const std::string error = clip.validate(); !error.empty()) {
    std::fprintf(stderr, "invalid clip: %s\n", error.c_str());
    violated("the reader returned an invalid clip");
  }
  // The writer may add channels (three rotations for a joint that had none), so the second read
  // uses the default limits.
  const std::string written = mib::format_bvh(clip);
  const mib::Clip again = mib::parse_bvh(written, "fuzz (written)");
  if (again.num_frames() != clip.num_frames()) violated("frame count changed on re-reading");
  if (again.frame_time != clip.frame_time) violated("frame time changed on re-reading");
  if (!mib::skeletons_equal(clip.skeleton, again.skeleton, 0.0)) {
    violated("skeleton changed on re-reading");
  }
  return 0;
}
