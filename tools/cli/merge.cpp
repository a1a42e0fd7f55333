// strata merge: shard outputs combined into the output of one run (batch_shard.hpp).
#include <cstdio>

#include "batch_shard.hpp"
#include "cli.hpp"

namespace strata::cli {

int cmd_merge(const std::vector<std::string>& argv) {
  Args a(argv, {"quiet"});
  a.check_known({"out", "quiet"});
  if (!a.has("out")) throw UsageError("--out OUT is required");
  if (a.positional().empty()) throw UsageError("expected the shard outputs: SHARD.jsonl...");
  const std::string out = *a.get("out");
  size_t lines = merge_batch_shards(out, a.positional());
  if (!a.has("quiet"))
    std::fprintf(stderr, "strata merge: %zu shards, %zu lines -> %s (and %s)\n", a.positional().size(), lines,
                 out.c_str(), manifest_path(out).c_str());
  return 0;
}

}  // namespace strata::cli
