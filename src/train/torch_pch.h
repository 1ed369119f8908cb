// The LibTorch headers the training layer uses, precompiled once per build (see
// src/CMakeLists.txt): parsing them costs ~26 s and 1.2 GB per translation unit otherwise. Sources
// still include what they use; with the precompiled header those includes cost nothing.
#ifndef MIB_SRC_TRAIN_TORCH_PCH_H_
#define MIB_SRC_TRAIN_TORCH_PCH_H_

#include <ATen/Parallel.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>
#include <torch/serialize/archive.h>
#include <torch/types.h>
#include <torch/utils.h>
// clang-format off
// Last: torch/fft.h uses torch::Tensor without including its definition.
#include <torch/fft.h>
// clang-format on

#endif  // MIB_SRC_TRAIN_TORCH_PCH_H_
