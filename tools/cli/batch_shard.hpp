// strata batch's shards: the manifest beside every results file, and `strata merge` of shards.
//
// `strata batch --out R.jsonl` writes R.jsonl.manifest beside its results (JSON Lines): a
// header line saying what the run is, then the images it is to hold, one JSON string per line,
// in the order R.jsonl holds them (sorted paths):
//
//   {"strata_batch_manifest":1,"shard":1,"shards":4,"images":10,"folder":"scenes","folder_images":40,
//    "digest":{"rules":"...","calibration":"...","task":"...","options":"...","folder":"..."}}
//   "scenes/s0001.png"
//   ...
//
// The digests (merge_kinds.hpp: fnv1a_hex) are of what decides a line's content: the program (bk,
// rules, objective), the calibration, the task (catalogue, world, heights, population), the
// options (alternatives, floor, limits, grounding, pixel bound) and the whole folder's image list.
// `--resume` refuses a results file whose manifest differs, and `strata merge` refuses shards
// whose manifests do not make one run.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace strata::cli {

struct BatchManifest {
  size_t shard = 0, shards = 1;
  size_t images = 0;         ///< images this shard holds when complete
  std::string folder;        ///< the folder as given
  size_t folder_images = 0;  ///< images of the whole folder (every shard)
  std::map<std::string, std::string> digest;  ///< part ("rules", ...) -> hex digest
};

/// R.jsonl -> R.jsonl.manifest.
std::string manifest_path(const std::string& results);

/// Writes the manifest (header and `images`, sorted as the results are) atomically.
void write_manifest(const std::string& results, const BatchManifest& m, const std::vector<std::string>& images);

/// The manifest's header; throws std::runtime_error naming the path when it is missing or not
/// a manifest.
BatchManifest read_manifest(const std::string& results);

/// The first part whose digest differs ("rules", "calibration", ...), or "" when they agree.
std::string differing_part(const BatchManifest& a, const BatchManifest& b);

/// `strata merge --out OUT SHARD.jsonl...`: the shards' lines merged into exactly the file one
/// `strata batch` of the whole folder writes (and its manifest), streaming: memory grows with
/// the number of shards, not of images. Refuses, with std::runtime_error naming what is wrong and
/// writing nothing, a set that misses a shard, has one twice, mixes runs (shard counts, rules,
/// calibration, task, options, folder), holds an image twice, or misses images (each named,
/// with its shard: a task that failed or is still running). A shard may hold its lines in more
/// than one sorted run (a `--resume --retry-errors` appends its retries); a partial last line (a
/// killed task) counts as missing. Returns the number of lines written.
size_t merge_batch_shards(const std::string& out, const std::vector<std::string>& shards);

}  // namespace strata::cli
