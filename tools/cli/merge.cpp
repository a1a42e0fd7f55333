// strata merge: shard outputs combined into the output of one run: batch's .jsonl shards
// (batch_shard.hpp), robustness and experiment shard folders (merge_kinds.hpp).
#include <cstdio>
#include <string>
#include <vector>

#include "batch_shard.hpp"
#include "cli.hpp"
#include "merge_kinds.hpp"

namespace strata::cli {

int cmd_merge(const std::vector<std::string>& argv) {
  Args a(argv, {"quiet"});
  a.check_known({"out", "quiet"});
  if (!a.has("out")) throw UsageError("--out OUT is required");
  const std::vector<std::string>& inputs = a.positional();
  if (inputs.empty()) throw UsageError("expected the shard outputs: SHARD.jsonl... or SHARD_DIR...");
  const std::string out = *a.get("out");
  if (is_robustness_shard(inputs[0])) return merge_robustness_shards(out, inputs);
  if (is_experiment_shard(inputs[0])) return merge_experiment_shards(out, inputs);
  size_t lines = merge_batch_shards(out, inputs);
  if (!a.has("quiet"))
    std::fprintf(stderr, "strata merge: %zu shards, %zu lines -> %s (and %s)\n", inputs.size(), lines, out.c_str(),
                 manifest_path(out).c_str());
  return 0;
}

}  // namespace strata::cli
