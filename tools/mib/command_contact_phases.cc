// `mib contact-phases`: the contact-based phases (mib/core/contact_phases.h) of every clip, and of
// its mirror, written as phase files that `mib prepare` reads like the learned ones.
//
//   mib contact-phases --profile P.json --data DIR... --out DIR [--split train|test|all]
//
// Every .bvh under the --data folders (recursively; files may be named directly) in the split is
// read, prepared at the profile's frame rate (build_motion_sequence, original and mirrored) and
// its phases go to DIR/<stem>.phases and DIR/<stem>.mirror.phases (phase_file.h). Clips are
// processed on --threads threads; progress goes to stderr. The first clip is processed alone and
// stops the run if it fails (a profile that does not fit fails there, at once); after it, a clip
// that fails is reported and the others are still written, and the exit status is then 1. The
// output folder may not lie inside a data folder: derived files never mix with the motion capture.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "commands.h"
#include "mib/core/contact_phases.h"
#include "mib/core/motion_sequence.h"
#include "mib/eval/progress.h"
#include "mib/offline/bvh.h"
#include "mib/offline/dataset_split.h"
#include "mib/offline/error.h"
#include "mib/offline/phase_file.h"
#include "mib/offline/profile_io.h"

namespace mib::cli {
namespace {

namespace fs = std::filesystem;

struct ContactPhasesOptions {
  std::string profile;
  std::vector<std::string> data;
  std::string out;
  std::string split = "all";
  int threads = 2;
  bool skip_existing = false;
  bool quiet = false;
};

fs::path normalised(const fs::path& path) {
  std::error_code ec;
  fs::path result = fs::weakly_canonical(fs::absolute(path), ec);
  if (ec) result = fs::absolute(path).lexically_normal();
  // "out/" and "out" are one folder.
  if (result.has_parent_path() && result.filename().empty()) result = result.parent_path();
  return result;
}

// Whether `path` is `folder` or lies below it, after resolving "..", "." and links that exist.
bool is_within(const fs::path& path, const fs::path& folder) {
  const fs::path p = normalised(path), f = normalised(folder);
  auto pi = p.begin();
  for (auto fi = f.begin(); fi != f.end(); ++fi, ++pi) {
    if (fi->empty()) continue;  // a trailing separator
    if (pi == p.end() || *pi != *fi) return false;
  }
  return true;
}

// Derived files never go into the motion-capture folders: --out may not be a --data folder or lie
// inside one, nor be the folder of a clip named directly.
void check_output_folder(const ContactPhasesOptions& options,
                         const std::vector<std::string>& files) {
  std::error_code ec;
  if (fs::exists(options.out, ec) && !fs::is_directory(options.out, ec)) {
    throw Error("--out " + options.out + " exists and is not a folder");
  }
  for (const std::string& data : options.data) {
    if (fs::is_directory(data, ec) && is_within(options.out, data)) {
      throw Error("--out " + options.out + " is inside the data folder " + data +
                  ": write the phases somewhere else (e.g. beside the data, in phases-contact/)");
    }
  }
  for (const std::string& file : files) {
    const fs::path folder = fs::path(file).parent_path();
    if (normalised(folder.empty() ? fs::path(".") : folder) == normalised(options.out)) {
      throw Error("--out " + options.out + " holds the clip " + file +
                  ": write the phases into a folder of their own");
    }
  }
  // Flat output: two clips with one stem would overwrite each other's phases.
  std::map<std::string, std::string> owners;
  for (const std::string& file : files) {
    const auto [it, inserted] = owners.emplace(phase_file_name(file, false), file);
    if (!inserted) {
      throw Error("two clips would write the same phase file " + it->first + ": " + it->second +
                  " and " + file + " (process them in separate runs with separate --out)");
    }
  }
}

struct ClipResult {
  long long frames = 0;
  bool skipped = false;
};

ClipResult process_clip(const std::string& path, const SkeletonProfile& profile,
                        const ContactPhasesOptions& options) {
  const fs::path out_dir(options.out);
  const std::string original_path = (out_dir / phase_file_name(path, false)).string();
  const std::string mirror_path = (out_dir / phase_file_name(path, true)).string();
  ClipResult result;
  if (options.skip_existing && fs::exists(original_path) && fs::exists(mirror_path)) {
    result.skipped = true;
    return result;
  }
  const Clip clip = read_bvh(path);
  for (const bool mirrored : {false, true}) {
    MotionSequence sequence;
    MotionSequenceOptions sequence_options;
    sequence_options.mirrored = mirrored;
    std::string error;
    if (!build_motion_sequence(clip, profile, sequence_options, &sequence, &error)) {
      throw Error(path + ": " + error);
    }
    PhaseFile file;
    file.series = contact_phases(sequence);
    file.mirrored = mirrored;
    file.source = fs::path(path).filename().string();
    write_phase_file(file, mirrored ? mirror_path : original_path);
    result.frames += sequence.num_frames();
  }
  return result;
}

void run_contact_phases(const ContactPhasesOptions& options) {
  if (options.threads < 1) throw Error("--threads must be at least 1");
  DatasetSplit split = DatasetSplit::kAll;
  if (!parse_dataset_split(options.split, &split)) {
    throw Error("--split " + options.split + ": expected train, test or all");
  }
  const SkeletonProfile profile = read_profile(options.profile);
  const std::vector<std::string> files = select_split(find_motion_files(options.data), split);
  if (files.empty()) {
    throw Error(fmt::format("no .bvh files of the {} split under the --data paths",
                            dataset_split_name(split)));
  }
  check_output_folder(options, files);
  std::error_code ec;
  fs::create_directories(options.out, ec);
  if (ec) throw Error("cannot create --out " + options.out + ": " + ec.message());

  // The first clip alone, and a failure there stops the run: a profile that does not fit the data
  // fails at once rather than once per clip.
  const auto start = std::chrono::steady_clock::now();
  eval::ProgressLine progress(stderr, isatty(fileno(stderr)) != 0);
  if (!options.quiet) {
    progress.start(fmt::format("contact phases ({} split, {} threads)", dataset_split_name(split),
                               options.threads));
  }
  ClipResult first = process_clip(files[0], profile, options);
  long long frames = first.frames, skipped = first.skipped ? 1 : 0;
  if (!options.quiet) progress.update("", 1, static_cast<long long>(files.size()), "clips");

  // Longest clips first, so that no thread is left with one long take at the end; the files are
  // independent, so the order changes nothing but the time.
  std::vector<size_t> order;
  std::vector<std::uintmax_t> sizes(files.size(), 0);
  for (size_t i = 1; i < files.size(); ++i) {
    order.push_back(i);
    sizes[i] = fs::file_size(files[i], ec);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return sizes[a] > sizes[b]; });

  std::mutex mutex;
  std::atomic<size_t> next{0};
  long long done = 1;
  std::vector<std::pair<std::string, std::string>> failures;  // (path, message)
  std::string internal_error;
  auto work = [&] {
    for (size_t k = next++; k < order.size(); k = next++) {
      const size_t i = order[k];
      ClipResult result;
      std::string failure;
      bool internal = false;
      try {
        result = process_clip(files[i], profile, options);
      } catch (const Error& e) {
        failure = e.what();
      } catch (const std::exception& e) {
        failure = e.what();
        internal = true;
      }
      const std::lock_guard<std::mutex> lock(mutex);
      frames += result.frames;
      skipped += result.skipped ? 1 : 0;
      if (!failure.empty()) {
        failures.emplace_back(files[i], failure);
        if (internal && internal_error.empty()) internal_error = files[i] + ": " + failure;
      }
      ++done;
      if (!options.quiet) progress.update("", done, static_cast<long long>(files.size()), "clips");
    }
  };
  std::vector<std::thread> workers;
  const int threads = std::min<int>(options.threads, static_cast<int>(files.size()));
  for (int t = 0; t < threads; ++t) workers.emplace_back(work);
  for (std::thread& worker : workers) worker.join();
  if (!options.quiet) progress.finish();

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const long long written =
      static_cast<long long>(files.size()) - skipped - static_cast<long long>(failures.size());
  std::fprintf(stderr,
               "mib: wrote the phases of %lld clip%s (%lld frames, original and mirrored) into "
               "%s in %s%s\n",
               written, written == 1 ? "" : "s", frames, options.out.c_str(),
               eval::format_duration(seconds).c_str(),
               skipped > 0 ? fmt::format("; {} clips already had them", skipped).c_str() : "");
  std::sort(failures.begin(), failures.end());
  for (const auto& [path, message] : failures) {
    std::fprintf(stderr, "mib: error: %s\n", message.c_str());
  }
  if (!internal_error.empty()) throw std::runtime_error(internal_error);
  if (!failures.empty()) {
    throw Error(fmt::format("{} of {} clips failed (listed above)", failures.size(), files.size()));
  }
}

}  // namespace

void register_contact_phases_command(CLI::App& app) {
  auto options = std::make_shared<ContactPhasesOptions>();
  CLI::App* command = app.add_subcommand(
      "contact-phases",
      "Contact-based phases (the paper's baseline) of every clip and its mirror, as phase files");
  command->add_option("--profile", options->profile, "Skeleton profile JSON (its contact bones)")
      ->required()
      ->check(CLI::ExistingFile)
      ->type_name("P.json");
  command->add_option("--data", options->data, "BVH files or folders (searched recursively)")
      ->required()
      ->type_name("DIR...");
  command->add_option("--out", options->out, "Folder for the phase files (created if needed)")
      ->required()
      ->type_name("DIR");
  command
      ->add_option("--split", options->split,
                   "Which clips: train, test (held out: Bandai Namco takes ending in 0, LaFAN1 "
                   "subject 4, the 5 dog test takes) or all")
      ->check(CLI::IsMember({"train", "test", "all"}))
      ->capture_default_str();
  command->add_option("--threads", options->threads, "Clips processed at once")
      ->capture_default_str();
  command->add_flag("--skip-existing", options->skip_existing,
                    "Leave clips whose two phase files exist (to resume a run)");
  command->add_flag("-q,--quiet", options->quiet, "No progress on stderr");
  command->footer(
      "Output: DIR/<stem>.phases and DIR/<stem>.mirror.phases per clip, one channel per contact\n"
      "sensor in profile order, at the profile's frame rate. Algorithm: "
      "mib/core/contact_phases.h.\n"
      "Example:\n"
      "  mib contact-phases --profile profiles/bandai-namco.json \\\n"
      "      --data $MIB_DATA/bandai-namco --out $MIB_DATA/phases-contact/bandai-namco");
  command->callback([options] { run_contact_phases(*options); });
}

}  // namespace mib::cli
