// The JSON API of the authoring tool (`mib serve`), independent of any HTTP library: a request
// (method, path, query parameters, body) in, a response (status, content type, body) out.
// docs/authoring_tool.md documents every route, its JSON and its errors.
//
// Compositions are keys files (docs/keys_format.md), parsed by parse_keys_file and in-betweened by
// generate_from_keys with `mib generate`'s defaults, so the tool and `mib generate --keys F --data
// DIR` give the same motion. Clip names are relative to the data folders (ClipRoots); nothing is
// ever written into them.
//
// Every bad request gets status 400 (404 for an unknown route, 405 for a wrong method) and the
// body {"error": "..."} naming the field and what was expected. handle() is safe to call from
// several threads at once: the clip cache and the in-betweening are serialised by a mutex (the
// model is only read).
#ifndef MIB_SERVER_AUTHORING_API_H_
#define MIB_SERVER_AUTHORING_API_H_

#include <cstddef>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mib/authoring/clip_frame_cache.h"
#include "mib/authoring/clip_roots.h"
#include "mib/authoring/keys_generation.h"
#include "mib/runtime/model.h"

namespace mib {

struct ApiLimits {
  size_t max_body_bytes = 1 << 20;  // a keys file of a few hundred keys is a few tens of kB
  int max_keys = 500;
  int max_path_points = 2000;
  double max_seconds = 120.0;    // the last key's time: bounds a request's work (~1 ms a frame)
  size_t max_clips = 100000;     // clips listed
  size_t max_cached_clips = 64;  // clips kept in memory (about 1 MB a minute of motion each)
};

struct ApiRequest {
  std::string method;                                      // "GET", "POST", ...
  std::string path;                                        // "/api/generate"
  std::vector<std::pair<std::string, std::string>> query;  // decoded, in order
  std::string_view body;
};

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::string filename;  // when set, the body is a download of this name
};

// {"error": message} with `status`.
ApiResponse api_error(int status, std::string_view message);

class AuthoringApi {
 public:
  // `model` must outlive the API; `model_name` is shown in the page (e.g. the file name).
  AuthoringApi(const RuntimeModel& model, std::string model_name, ClipRoots roots,
               ApiLimits limits = {});

  const ApiLimits& limits() const { return limits_; }
  const ClipRoots& roots() const { return roots_; }

  // Any request under /api/; never throws.
  ApiResponse handle(const ApiRequest& request);

 private:
  ApiResponse route(const ApiRequest& request);
  ApiResponse info() const;
  ApiResponse clips() const;
  ApiResponse clip(const ApiRequest& request);
  ApiResponse check_keys(const ApiRequest& request) const;
  ApiResponse generate(const ApiRequest& request);
  ApiResponse export_motion(const ApiRequest& request);

  // `plan` (clips resolved) in-betweened with `mib generate`'s defaults, under the lock.
  KeysGeneration in_between(const KeysFile& plan);
  // Drops the clip cache when adding `keys` (clip paths, "#mirror" for mirrored) would take it
  // past the limit; then records them. Under the lock.
  void make_room(const std::vector<std::string>& keys);

  const RuntimeModel& model_;
  std::string model_name_;
  ClipRoots roots_;
  ApiLimits limits_;
  std::mutex mutex_;  // guards everything below
  std::unique_ptr<ClipFrameCache> cache_;
  std::set<std::string> cached_;  // what cache_ holds (it has no size of its own)
};

}  // namespace mib

#endif  // MIB_SERVER_AUTHORING_API_H_
