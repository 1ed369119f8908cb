// A crowd: many characters of one model stepped together, so that their network passes run as
// batches (moe_batch_network.h) that stream each expert's weights once per step rather than once
// per character.
//
// The crowd owns its controllers (one InBetweeningController per character, all sharing one
// 16-bit weight copy when MoeOptions::weights asks for one). step() runs begin_step() for every
// character with a target, one MoeBatchNetwork::predict_batch() over their inputs and
// finish_step() for each; characters move as if each were stepped alone (up to the order of
// float additions in the network). With `threads` > 1 the characters are split into contiguous
// ranges, each stepped by its own thread with its own batch network; the calling thread takes the
// first range, the others are std::threads started in the constructor and parked between steps.
// Set targets, paths and start() through character(i) between steps, never during one.
//
// A controller's own gate() is not updated by crowd steps. step() allocates nothing.
#ifndef MIB_RUNTIME_CROWD_H_
#define MIB_RUNTIME_CROWD_H_

#include <Eigen/Core>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "mib/runtime/controller.h"
#include "mib/runtime/model.h"
#include "mib/runtime/moe_batch_network.h"

namespace mib {

struct CrowdOptions {
  ControllerOptions controller;  // for every character (controller.network: the network options)
  int threads = 1;               // >= 1; more threads than characters are not started
};

class Crowd {
 public:
  // `model` must outlive the crowd and pass validate_model().
  Crowd(const RuntimeModel& model, int characters, CrowdOptions options = {});
  ~Crowd();
  Crowd(const Crowd&) = delete;
  Crowd& operator=(const Crowd&) = delete;

  int size() const { return static_cast<int>(characters_.size()); }
  int threads() const { return static_cast<int>(workers_.size()); }
  InBetweeningController& character(int i) { return *characters_[static_cast<size_t>(i)]; }
  const InBetweeningController& character(int i) const {
    return *characters_[static_cast<size_t>(i)];
  }

  // Advances every character that has a target by one frame; returns how many moved.
  int step();

 private:
  struct Worker {
    int first = 0, last = 0;  // the characters [first, last)
    std::unique_ptr<MoeBatchNetwork> network;
    Eigen::MatrixXf inputs, outputs;
    Eigen::VectorXf output;
    std::vector<int> stepping;
    int stepped = 0;
  };

  void run_worker(Worker& worker);
  void thread_main(size_t index);

  std::vector<std::unique_ptr<InBetweeningController>> characters_;
  std::vector<Worker> workers_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  long generation_ = 0;
  int pending_ = 0;
  bool stopping_ = false;
};

}  // namespace mib

#endif  // MIB_RUNTIME_CROWD_H_
