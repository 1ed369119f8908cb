// Internal to the dataset file: the JSON form of DatasetHeader (docs/dataset_format.md).
#ifndef MIB_SRC_OFFLINE_DATASET_HEADER_JSON_H_
#define MIB_SRC_OFFLINE_DATASET_HEADER_JSON_H_

#include <string>

#include "mib/offline/dataset_file.h"

namespace mib::internal {

std::string format_dataset_header(const DatasetHeader& header);

// Throws Error naming `source` when a key is missing or has the wrong type, or the shapes do not
// agree with each other.
DatasetHeader parse_dataset_header(const std::string& json, const std::string& source);

}  // namespace mib::internal

#endif  // MIB_SRC_OFFLINE_DATASET_HEADER_JSON_H_
