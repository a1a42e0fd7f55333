// strata merge: the shard folders of a split run back into the one-machine run's files
// (merge_kinds.hpp: robustness and experiment shards).
#include <string>
#include <vector>

#include "cli.hpp"
#include "merge_kinds.hpp"

namespace strata::cli {

int cmd_merge(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"out"});
  auto out = a.get("out");
  if (!out) throw UsageError("--out is required");
  const std::vector<std::string>& inputs = a.positional();
  if (inputs.empty()) throw UsageError("no shards given");
  if (is_robustness_shard(inputs[0])) return merge_robustness_shards(*out, inputs);
  if (is_experiment_shard(inputs[0])) return merge_experiment_shards(*out, inputs);
  throw UsageError("merge: batch shards are not supported yet");
}

}  // namespace strata::cli
