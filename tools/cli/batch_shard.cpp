// strata batch's manifests and the streaming merge of its shards (batch_shard.hpp).
#include "batch_shard.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <memory>
#include <queue>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "output.hpp"

namespace strata::cli {

namespace {

using json = nlohmann::ordered_json;

constexpr const char* kParts[] = {"rules", "calibration", "task", "options", "folder"};

std::string shard_name(size_t i, size_t n) { return std::to_string(i) + "/" + std::to_string(n); }

// The "image" of one results line; throws naming the place when the line is not one.
std::string image_of(const std::string& line, const std::string& path, size_t lineno) {
  json j;
  try {
    j = json::parse(line);
  } catch (const std::exception&) {
    throw std::runtime_error(path + ":" + std::to_string(lineno) + ": not a JSON line of strata batch");
  }
  if (!j.is_object() || !j.contains("image") || !j["image"].is_string())
    throw std::runtime_error(path + ":" + std::to_string(lineno) + ": a line without \"image\" (not strata batch's output)");
  return j["image"].get<std::string>();
}

// One sorted run of a shard's results (bytes [begin, end) of the file), read a line at a time.
struct RunCursor {
  size_t shard = 0;
  std::string path;
  std::unique_ptr<std::ifstream> in;
  std::streamoff end = 0, pos = 0;
  size_t lineno = 0;
  std::string line, key;
  bool next() {
    if (pos >= end || !std::getline(*in, line)) return false;
    pos += std::streamoff(line.size()) + 1;
    ++lineno;
    key = image_of(line, path, lineno);
    return true;
  }
};

// A shard's manifest's image list, read a line at a time.
struct ListCursor {
  size_t shard = 0;
  std::string path;
  std::unique_ptr<std::ifstream> in;
  size_t lineno = 1;
  std::string key;
  bool next() {
    std::string line;
    if (!std::getline(*in, line)) return false;
    ++lineno;
    try {
      key = json::parse(line).get<std::string>();
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": not an image path (a damaged manifest)");
    }
    return true;
  }
};

// A manifest's first line.
std::string manifest_header(const BatchManifest& m) {
  json head;
  head["strata_batch_manifest"] = 1;
  head["shard"] = m.shard;
  head["shards"] = m.shards;
  head["images"] = m.images;
  head["folder"] = m.folder;
  head["folder_images"] = m.folder_images;
  json d = json::object();
  for (const char* p : kParts)
    if (m.digest.count(p)) d[p] = m.digest.at(p);
  head["digest"] = d;
  return head.dump() + "\n";
}

template <class C>
struct Later {  // a min-heap on (key, shard)
  bool operator()(const C* a, const C* b) const { return a->key != b->key ? a->key > b->key : a->shard > b->shard; }
};

}  // namespace

std::string manifest_path(const std::string& results) { return results + ".manifest"; }

void write_manifest(const std::string& results, const BatchManifest& m, const std::vector<std::string>& images) {
  AtomicFile f(manifest_path(results));
  f.write(manifest_header(m));
  for (const auto& i : images) f.write(json(i).dump() + "\n");
  f.commit();
}

BatchManifest read_manifest(const std::string& results) {
  const std::string path = manifest_path(results);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read the manifest of " + results +
                                    " (strata batch writes it beside its results; was " + results + " written by it?)");
  std::string line;
  std::getline(in, line);
  BatchManifest m;
  try {
    json h = json::parse(line);
    if (!h.contains("strata_batch_manifest")) throw std::runtime_error("");
    m.shard = h.at("shard").get<size_t>();
    m.shards = h.at("shards").get<size_t>();
    m.images = h.at("images").get<size_t>();
    m.folder = h.at("folder").get<std::string>();
    m.folder_images = h.at("folder_images").get<size_t>();
    for (auto& [k, v] : h.at("digest").items()) m.digest[k] = v.get<std::string>();
  } catch (const std::exception&) {
    throw std::runtime_error(path + ":1: not a strata batch manifest");
  }
  if (m.shards == 0 || m.shard >= m.shards) throw std::runtime_error(path + ":1: shard " + shard_name(m.shard, m.shards) + " is not a shard");
  return m;
}

std::string differing_part(const BatchManifest& a, const BatchManifest& b) {
  for (const char* p : kParts) {
    auto x = a.digest.find(p), y = b.digest.find(p);
    std::string u = x == a.digest.end() ? "" : x->second, v = y == b.digest.end() ? "" : y->second;
    if (u != v) return p;
  }
  return "";
}

size_t merge_batch_shards(const std::string& out, const std::vector<std::string>& shards) {
  if (shards.empty()) throw std::runtime_error("no shard given");
  // 1. The manifests make one run: one shard count, every index once, the same digests.
  std::vector<BatchManifest> ms;
  for (const auto& s : shards) ms.push_back(read_manifest(s));
  const size_t n = ms[0].shards;
  std::vector<int> by_index(n, -1);
  for (size_t i = 0; i < ms.size(); ++i) {
    if (ms[i].shards != n)
      throw std::runtime_error("" + shards[i] + " is shard " + shard_name(ms[i].shard, ms[i].shards) + " but " +
                               shards[0] + " is shard " + shard_name(ms[0].shard, n) + ": the shard counts differ");
    std::string part = differing_part(ms[0], ms[i]);
    if (!part.empty())
      throw std::runtime_error("" + shards[i] + " and " + shards[0] + " are of different runs: their " + part +
                               (part == "folder" ? " (the folder's image list)" : "") + " differ");
    if (ms[i].folder_images != ms[0].folder_images)
      throw std::runtime_error("" + shards[i] + " and " + shards[0] + " are of folders of different sizes");
    if (by_index[ms[i].shard] >= 0)
      throw std::runtime_error("shard " + shard_name(ms[i].shard, n) + " is given twice: " +
                               shards[size_t(by_index[ms[i].shard])] + " and " + shards[i]);
    by_index[ms[i].shard] = int(i);
  }
  std::string missing;
  size_t n_missing = 0;
  for (size_t k = 0; k < n; ++k)
    if (by_index[k] < 0) missing += (n_missing++ ? ", " : "") + shard_name(k, n);
  if (n_missing)
    throw std::runtime_error("" + std::string(n_missing == 1 ? "shard " : "shards ") + missing +
                             (n_missing == 1 ? " is" : " are") + " missing");
  size_t total = 0;
  for (const auto& m : ms) total += m.images;
  if (total != ms[0].folder_images)
    throw std::runtime_error("the shards' manifests list " + std::to_string(total) + " images, the folder " +
                             std::to_string(ms[0].folder_images));
  std::vector<std::string> inputs = shards;
  for (const auto& s : shards) inputs.push_back(manifest_path(s));
  refuse_output_over_input(out, inputs);
  refuse_output_over_input(manifest_path(out), inputs);

  // 2. Each shard's results as sorted runs (a --resume --retry-errors appends a run); a partial
  // last line (a killed task) is left out, and its image counts as missing.
  std::vector<std::unique_ptr<RunCursor>> runs;
  std::vector<bool> partial(shards.size(), false);
  for (size_t i = 0; i < shards.size(); ++i) {
    std::ifstream in(shards[i], std::ios::binary);
    if (!in) throw std::runtime_error(shards[i] + ": cannot read");
    std::string line, prev;
    std::streamoff off = 0, begin = 0;
    size_t lineno = 0, begin_line = 0;
    bool any = false;
    auto close_run = [&](std::streamoff end) {
      auto c = std::make_unique<RunCursor>();
      c->shard = i;
      c->path = shards[i];
      c->in = std::make_unique<std::ifstream>(shards[i], std::ios::binary);
      c->in->seekg(begin);
      c->pos = begin;
      c->end = end;
      c->lineno = begin_line;
      if (!*c->in) throw std::runtime_error(shards[i] + ": cannot read");
      runs.push_back(std::move(c));
    };
    while (std::getline(in, line)) {
      if (in.eof()) {  // no newline: a line cut off by a kill
        partial[i] = true;
        break;
      }
      ++lineno;
      std::string key = image_of(line, shards[i], lineno);
      if (any && key == prev) throw std::runtime_error(shards[i] + ":" + std::to_string(lineno) + ": " + key + " twice");
      if (any && key < prev) {
        close_run(off);
        begin = off;
        begin_line = lineno - 1;
      }
      any = true;
      prev = std::move(key);
      off += std::streamoff(line.size()) + 1;
    }
    if (any) close_run(off);
  }

  // 3. Merged against the manifests' lists: every listed image once, nothing else.
  std::vector<std::unique_ptr<ListCursor>> lists;
  for (size_t i = 0; i < shards.size(); ++i) {
    auto c = std::make_unique<ListCursor>();
    c->shard = i;
    c->path = manifest_path(shards[i]);
    c->in = std::make_unique<std::ifstream>(c->path, std::ios::binary);
    std::string head;
    if (!*c->in || !std::getline(*c->in, head)) throw std::runtime_error(c->path + ": cannot read");
    lists.push_back(std::move(c));
  }
  std::priority_queue<RunCursor*, std::vector<RunCursor*>, Later<RunCursor>> rq;
  std::priority_queue<ListCursor*, std::vector<ListCursor*>, Later<ListCursor>> lq;
  for (auto& r : runs)
    if (r->next()) rq.push(r.get());
  for (auto& l : lists)
    if (l->next()) lq.push(l.get());

  std::error_code ec;
  // a manifest beside a results file, none beside a device or a pipe (--out /dev/stdout)
  const bool with_manifest = !std::filesystem::exists(out, ec) || std::filesystem::is_regular_file(out, ec);
  AtomicFile results(out);
  BatchManifest whole = ms[0];
  whole.shard = 0;
  whole.shards = 1;
  whole.images = whole.folder_images;
  std::optional<AtomicFile> manifest_file;
  if (with_manifest) manifest_file.emplace(manifest_path(out));
  struct {
    std::optional<AtomicFile>* f;
    void write(std::string_view b) {
      if (*f) (*f)->write(b);
    }
  } manifest{&manifest_file};
  manifest.write(manifest_header(whole));
  std::vector<std::vector<std::string>> lacking(shards.size());  // per shard: its missing images (first ten)
  std::vector<size_t> lacking_n(shards.size(), 0);
  std::vector<std::string> problems;  // images twice, images no manifest lists, images in the wrong shard
  size_t written = 0, problem_n = 0;
  auto problem = [&](std::string s) {
    if (problems.size() < 10) problems.push_back(std::move(s));
    ++problem_n;
  };
  std::string last;
  bool have_last = false;
  while (!rq.empty() || !lq.empty()) {
    RunCursor* r = rq.empty() ? nullptr : rq.top();
    ListCursor* l = lq.empty() ? nullptr : lq.top();
    if (r && have_last && r->key == last) {  // the same image again
      problem(r->key + " twice (again in " + r->path + ")");
      rq.pop();
      if (r->next()) rq.push(r);
      continue;
    }
    if (r && l && r->key == l->key) {
      if (r->shard != l->shard)
        problem(r->key + " is in " + r->path + " but belongs to " + shards[l->shard]);
      results.write(r->line + "\n");
      manifest.write(json(l->key).dump() + "\n");
      ++written;
      last = r->key;
      have_last = true;
      rq.pop();
      lq.pop();
      if (r->next()) rq.push(r);
      if (l->next()) lq.push(l);
    } else if (r && (!l || r->key < l->key)) {
      problem(r->key + " (in " + r->path + ") is in no shard's manifest");
      last = r->key;
      have_last = true;
      rq.pop();
      if (r->next()) rq.push(r);
    } else {
      if (lacking[l->shard].size() < 10) lacking[l->shard].push_back(l->key);
      ++lacking_n[l->shard];
      lq.pop();
      if (l->next()) lq.push(l);
    }
  }
  size_t lacking_total = 0;
  for (size_t x : lacking_n) lacking_total += x;
  if (lacking_total || problem_n) {
    std::string msg = "nothing written to " + out + ":";
    for (size_t i = 0; i < shards.size(); ++i) {
      if (!lacking_n[i]) continue;
      msg += "\n  shard " + shard_name(ms[i].shard, n) + " (" + shards[i] + ") lacks " + std::to_string(lacking_n[i]) +
             " of its " + std::to_string(ms[i].images) + " images" +
             (partial[i] ? " (its last line is cut off: the task was killed?)" : "") + ":";
      for (const auto& k : lacking[i]) msg += " " + k;
      if (lacking_n[i] > lacking[i].size()) msg += " ... (" + std::to_string(lacking_n[i] - lacking[i].size()) + " more)";
    }
    for (const auto& p : problems) msg += "\n  " + p;
    if (problem_n > problems.size()) msg += "\n  ... (" + std::to_string(problem_n - problems.size()) + " more problems)";
    if (lacking_total)
      msg += "\n  (run the lacking shards again with `strata batch ... --shard I/N --resume`, then merge)";
    throw std::runtime_error(msg);
  }
  results.commit();
  if (manifest_file) manifest_file->commit();
  return written;
}

}  // namespace strata::cli
