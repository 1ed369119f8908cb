// The shipped default model (models/bandai-namco.mib), read once per test program, for the tests
// that in-between real example clips with it.
#ifndef MIB_TESTS_SHIPPED_MODEL_H_
#define MIB_TESTS_SHIPPED_MODEL_H_

#include <gtest/gtest.h>

#include <string>

#include "mib/runtime/model.h"

namespace mib::test {

inline const RuntimeModel& default_model() {
  static const RuntimeModel model = [] {
    RuntimeModel m;
    std::string error;
    if (!read_model(std::string(MIB_SOURCE_DIR) + "/models/bandai-namco.mib", &m, &error)) {
      ADD_FAILURE() << error;
    }
    return m;
  }();
  return model;
}

}  // namespace mib::test

#endif  // MIB_TESTS_SHIPPED_MODEL_H_
