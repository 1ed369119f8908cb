#include "pae_checkpoint.h"

#include <c10/util/Exception.h>
#include <fmt/core.h>

#include <filesystem>
#include <sstream>

#include "mib/offline/error.h"
#include "mib/offline/file_util.h"

namespace mib::train {
namespace {

constexpr const char* kFormat = "mib-pae";
constexpr int64_t kFormatVersion = 1;

}  // namespace

void write_pae_checkpoint(const std::string& path, const PaeCheckpointHeader& header,
                          const PaeNetwork& network, const AdamWRestarts* optimizer) {
  std::ostringstream bytes;
  try {
    torch::serialize::OutputArchive archive;
    archive.write("mib_format", c10::IValue(std::string(kFormat)));
    archive.write("mib_format_version", c10::IValue(kFormatVersion));
    archive.write("options", c10::IValue(format_options_json(header.options)));
    archive.write("num_joints", c10::IValue(static_cast<int64_t>(header.num_joints)));
    archive.write("fps", c10::IValue(header.fps));
    archive.write("profile", c10::IValue(header.profile_json));
    archive.write("epochs_done", c10::IValue(static_cast<int64_t>(header.epochs_done)));
    archive.write("data_fingerprint", c10::IValue(header.data_fingerprint));
    archive.write("loss_history", torch::tensor(header.loss_history, torch::dtype(torch::kFloat64)),
                  /*is_buffer=*/true);
    torch::serialize::OutputArchive model;
    network->save(model);
    archive.write("model", model);
    if (optimizer != nullptr) {
      torch::serialize::OutputArchive state;
      optimizer->save(state);
      archive.write("optimizer", state);
    }
    archive.save_to(bytes);
  } catch (const c10::Error& e) {
    throw Error(
        fmt::format("{}: cannot write the checkpoint: {}", path, e.what_without_backtrace()));
  }
  write_file_atomically(path, bytes.str());
}

PaeCheckpointReader::PaeCheckpointReader(const std::string& path) : path_(path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such model file");
  const std::string not_pae = path + ": not a PAE checkpoint (written by mib train-phases)";
  try {
    archive_.load_from(path);
  } catch (const c10::Error&) {
    throw Error(not_pae + "; it is not a LibTorch archive");
  } catch (const std::exception& e) {
    throw Error(not_pae + ": " + e.what());
  }
  c10::IValue value;
  if (!archive_.try_read("mib_format", value) || !value.isString() ||
      value.toStringRef() != kFormat) {
    throw Error(not_pae);
  }
  if (!archive_.try_read("mib_format_version", value) || !value.isInt() ||
      value.toInt() != kFormatVersion) {
    throw Error(fmt::format("{}: PAE checkpoint version {} (this build reads version {})", path,
                            value.isInt() ? std::to_string(value.toInt()) : "?", kFormatVersion));
  }
  auto read = [&](const char* key) {
    c10::IValue out;
    if (!archive_.try_read(key, out)) {
      throw Error(fmt::format("{}: damaged PAE checkpoint: no \"{}\"", path, key));
    }
    return out;
  };
  try {
    header_.options = parse_options_json(read("options").toStringRef(), path);
    header_.num_joints = static_cast<int>(read("num_joints").toInt());
    header_.fps = read("fps").toDouble();
    header_.profile_json = read("profile").toStringRef();
    header_.epochs_done = static_cast<int>(read("epochs_done").toInt());
    header_.data_fingerprint = read("data_fingerprint").toStringRef();
    torch::Tensor history;
    if (archive_.try_read("loss_history", history, true) && history.numel() > 0) {
      history = history.to(torch::kFloat64).contiguous();
      const double* data = history.data_ptr<double>();
      header_.loss_history.assign(data, data + history.numel());
    }
  } catch (const c10::Error& e) {
    throw Error(fmt::format("{}: damaged PAE checkpoint: {}", path, e.what_without_backtrace()));
  }
  if (header_.num_joints < 1 || header_.num_joints > 4096 || !(header_.fps > 0.0) ||
      header_.epochs_done < 0) {
    throw Error(path + ": damaged PAE checkpoint: joints, frame rate or epochs out of range");
  }
}

void PaeCheckpointReader::load_network(PaeNetwork& network) {
  const std::string mismatch = path_ + ": the weights do not fit the network the header describes";
  // Reading replaces each tensor whatever its shape, so the shapes are checked afterwards.
  std::vector<std::vector<int64_t>> shapes;
  for (const torch::Tensor& t : network->parameters()) shapes.push_back(t.sizes().vec());
  for (const torch::Tensor& t : network->buffers()) shapes.push_back(t.sizes().vec());
  try {
    torch::serialize::InputArchive model;
    archive_.read("model", model);
    network->load(model);
  } catch (const c10::Error& e) {
    throw Error(fmt::format("{}: {}", mismatch, e.what_without_backtrace()));
  }
  size_t i = 0;
  for (const torch::Tensor& t : network->parameters()) {
    if (t.sizes().vec() != shapes[i++]) throw Error(mismatch);
  }
  for (const torch::Tensor& t : network->buffers()) {
    if (t.sizes().vec() != shapes[i++]) throw Error(mismatch);
  }
}

void PaeCheckpointReader::load_optimizer(AdamWRestarts& optimizer) {
  torch::serialize::InputArchive state;
  if (!archive_.try_read("optimizer", state)) {
    throw Error(path_ + ": the checkpoint has no optimiser state to resume from");
  }
  try {
    optimizer.load(state);
  } catch (const c10::Error& e) {
    throw Error(fmt::format("{}: damaged optimiser state: {}", path_, e.what_without_backtrace()));
  } catch (const Error& e) {
    throw Error(path_ + ": " + e.what());
  }
}

}  // namespace mib::train
