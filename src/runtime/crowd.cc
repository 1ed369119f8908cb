// Crowd (crowd.h).
#include "mib/runtime/crowd.h"

#include <algorithm>

namespace mib {

Crowd::Crowd(const RuntimeModel& model, int characters, CrowdOptions options) {
  const MoeNetwork network(model, options.controller.network);
  const int count = std::max(0, characters);
  characters_.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    characters_.push_back(
        std::make_unique<InBetweeningController>(model, options.controller, network));
  }
  const int threads = std::max(1, std::min(options.threads, std::max(1, count)));
  workers_.resize(static_cast<size_t>(threads));
  const MoeBatchNetwork* first = nullptr;
  for (int t = 0; t < threads; ++t) {
    Worker& worker = workers_[static_cast<size_t>(t)];
    worker.first = static_cast<int>(static_cast<long>(count) * t / threads);
    worker.last = static_cast<int>(static_cast<long>(count) * (t + 1) / threads);
    const int batch = std::max(1, worker.last - worker.first);
    // Every worker's network shares the first one's weight copy.
    worker.network = first == nullptr ? std::make_unique<MoeBatchNetwork>(network, batch)
                                      : std::make_unique<MoeBatchNetwork>(*first, batch);
    if (first == nullptr) first = worker.network.get();
    worker.inputs.setZero(worker.network->input_size(), batch);
    worker.outputs.setZero(worker.network->output_size(), batch);
    worker.output.setZero(worker.network->output_size());
    worker.stepping.assign(static_cast<size_t>(batch), 0);
  }
  for (size_t t = 1; t < workers_.size(); ++t) threads_.emplace_back(&Crowd::thread_main, this, t);
}

Crowd::~Crowd() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& thread : threads_) thread.join();
}

void Crowd::run_worker(Worker& worker) {
  int n = 0;
  for (int i = worker.first; i < worker.last; ++i) {
    InBetweeningController& c = *characters_[static_cast<size_t>(i)];
    if (!c.begin_step()) continue;
    worker.inputs.col(n) = c.input();
    worker.stepping[static_cast<size_t>(n++)] = i;
  }
  worker.stepped = n;
  if (n == 0) return;
  worker.network->predict_batch(worker.inputs.leftCols(n), worker.outputs.leftCols(n));
  for (int k = 0; k < n; ++k) {
    worker.output = worker.outputs.col(k);
    characters_[static_cast<size_t>(worker.stepping[static_cast<size_t>(k)])]->finish_step(
        worker.output);
  }
}

void Crowd::thread_main(size_t index) {
  long seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
    }
    run_worker(workers_[index]);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --pending_;
    }
    done_.notify_one();
  }
}

int Crowd::step() {
  if (!threads_.empty()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = static_cast<int>(threads_.size());
      ++generation_;
    }
    wake_.notify_all();
  }
  run_worker(workers_[0]);
  if (!threads_.empty()) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return pending_ == 0; });
  }
  int stepped = 0;
  for (const Worker& worker : workers_) stepped += worker.stepped;
  return stepped;
}

}  // namespace mib
