#include <algorithm>
// Tests of the perception layer: renderer, detector, attributes, calibration, grounding, CLI.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#ifdef STRATA_HAVE_ARUCO
#include <opencv2/aruco.hpp>
#endif

#include "strata/perception/perception.hpp"

namespace sp = strata::perception;
namespace fs = std::filesystem;

namespace {

const std::string kData = std::string(STRATA_SOURCE_DIR) + "/datasets";

struct Env {
  sp::Table world = sp::Table::load(kData + "/block_assembly/world.json");
  sp::Catalogue cat = sp::Catalogue::load(kData + "/block_assembly/catalogue.json");
};
const Env& env() {
  static Env e;
  return e;
}

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("strata_perception_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

}  // namespace

TEST(Catalogue, SixtyBlocksIndexedByMaterialColourShape) {
  const auto& cat = env().cat;
  ASSERT_EQ(cat.blocks.size(), 60u);
  for (const auto& b : cat.blocks) {
    EXPECT_EQ(b.id, cat.index_of(1, b.material) * 15 + cat.index_of(0, b.color) * 3 + cat.index_of(2, b.shape));
    EXPECT_EQ(b.constant, std::string("b").append(std::to_string(b.id)));
  }
  EXPECT_EQ(cat.find(60), nullptr);
  EXPECT_EQ(cat.find(17)->material, "brick");
}

TEST(Render, SameSeedSameBytesAndSidecar) {
  sp::SceneSpec spec;
  spec.noise = sp::parse_noise("pixel=1,blur=1,jpeg=1,jitter=1,occlusion=2");
  auto a = sp::render_scene(env().world, env().cat, spec, 7);
  auto b = sp::render_scene(env().world, env().cat, spec, 7);
  auto c = sp::render_scene(env().world, env().cat, spec, 8);
  ASSERT_EQ(a.image.size(), cv::Size(640, 480));
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a.image, c.image, cv::NORM_INF), 0);
  EXPECT_EQ(a.truth_json(), b.truth_json());
  auto j = nlohmann::json::parse(a.truth_json());
  EXPECT_EQ(j["blocks"].size(), 12u);
  auto atoms = j["true_atoms"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(atoms.begin(), atoms.end(), "blocked(s12)"), atoms.end());
  EXPECT_NE(std::find(atoms.begin(), atoms.end(), "material(b0,stone)"), atoms.end());
  // Distractors carry no material.
  EXPECT_EQ(std::find(atoms.begin(), atoms.end(), "material(b7,stone)"), atoms.end());
}

TEST(Render, BadNoiseAndTaskAreErrors) {
  EXPECT_THROW(sp::parse_noise("pixel"), std::invalid_argument);
  EXPECT_THROW(sp::parse_noise("sparkle=1"), std::invalid_argument);
  EXPECT_THROW(sp::parse_noise("pixel=-1"), std::invalid_argument);
  // A mixture sets each of its knobs; an unknown or empty part is an error.
  sp::Noise n = sp::parse_noise("pixel+contrast=2,jpeg=1");
  EXPECT_EQ(n.pixel, 2);
  EXPECT_EQ(n.contrast, 2);
  EXPECT_EQ(n.jpeg, 1);
  EXPECT_EQ(n.defocus, 0);
  EXPECT_THROW(sp::parse_noise("pixel+sparkle=1"), std::invalid_argument);
  EXPECT_THROW(sp::parse_noise("pixel+=1"), std::invalid_argument);
  EXPECT_EQ(sp::parse_population("plain"), sp::Population::plain);
  EXPECT_EQ(sp::parse_population("spares"), sp::Population::spares);
  EXPECT_THROW(sp::parse_population("Plain"), std::invalid_argument);
  sp::SceneSpec spec;
  spec.task.blocks = {99};
  EXPECT_THROW(sp::render_scene(env().world, env().cat, spec, 1), sp::PerceptionError);
}

TEST(Detect, NoiseFreeScenesGiveEveryBlockWithIdSiteAndLevel) {
  sp::Detector det(env().world, env().cat);
  for (auto kind : {sp::SceneKind::workspace, sp::SceneKind::state}) {
    for (uint64_t seed : {1, 2}) {
      sp::SceneSpec spec;
      spec.kind = kind;
      auto s = sp::render_scene(env().world, env().cat, spec, seed);
      auto dets = det.detect(s.image, s.camera);
      for (const auto& b : s.blocks) {
        bool found = false;
        for (const auto& d : dets)
          if (d.id == b.id && d.hamming == 0) {
            found = true;
            EXPECT_EQ(d.site, b.site) << "block " << b.id;
            EXPECT_EQ(d.level, b.level) << "block " << b.id;
            EXPECT_NEAR(d.corners[0][0], b.tag_corners[0][0], 2.0);
            EXPECT_NEAR(d.corners[0][1], b.tag_corners[0][1], 2.0);
          }
        EXPECT_TRUE(found) << "block " << b.id << " not detected (seed " << seed << ")";
      }
      for (const auto& d : dets) EXPECT_NE(env().cat.find(d.id), nullptr);
    }
  }
}

TEST(Detect, ConcurrentCallsEachGetTheirOwnDetector) {
  sp::Detector det(env().world, env().cat);
  sp::SceneSpec spec;
  spec.kind = sp::SceneKind::state;
  auto s = sp::render_scene(env().world, env().cat, spec, 3);
  size_t expect = det.detect(s.image, s.camera).size();
  std::vector<size_t> got(4);
  std::vector<std::thread> ts;
  for (size_t i = 0; i < got.size(); ++i)
    ts.emplace_back([&, i] {
      for (int k = 0; k < 2; ++k) got[i] = det.detect(s.image, s.camera).size();
    });
  for (auto& t : ts) t.join();
  for (size_t g : got) EXPECT_EQ(g, expect);
}

TEST(Detect, RejectsEmptyImageAndAcceptsTinyOnes) {
  sp::Detector det(env().world, env().cat);
  EXPECT_THROW(det.detect(cv::Mat(), env().world.camera), sp::PerceptionError);
  EXPECT_TRUE(det.detect(cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 0)), env().world.camera).empty());
}

TEST(Metrics, EqualMassEceAndNll) {
  std::vector<double> p = {0.9, 0.9, 0.9, 0.9, 0.1, 0.1, 0.1, 0.1};
  std::vector<int> y = {1, 1, 1, 1, 0, 0, 0, 0};
  EXPECT_NEAR(sp::ece_equal_mass(p, y, 2), 0.1, 1e-12);
  EXPECT_NEAR(sp::nll(p, y), -std::log(0.9), 1e-12);
  auto img = sp::reliability_diagram("t", p, p, y, 2);
  EXPECT_FALSE(img.empty());
}

TEST(Ground, ProblogFragmentAndJson) {
  sp::PerceivedBlock b;
  b.det.id = 17;
  b.det.site = "s22";
  b.det.level = 2;
  b.p_correct = 0.97;
  b.attrs[1] = sp::Distribution{{"stone", "brick", "glass", "wood", "none"}, {0.8, 0.0, 0.15, 0.0, 0.05}};
  sp::GroundOptions o;
  auto g = sp::ground({b}, {{"s12", true, 0.9}, {"s13", false, 0}}, o);
  std::string text = sp::to_problog(g);
  EXPECT_NE(text.find("0.97::block(b17).\n"), std::string::npos) << text;
  EXPECT_NE(text.find("0.97::at(b17,s22,z2).\n"), std::string::npos) << text;
  EXPECT_NE(text.find("0.8::material(b17,stone); 0.15::material(b17,glass) :- block(b17).\n"), std::string::npos) << text;
  EXPECT_NE(text.find("0.9::blocked(s12).\n"), std::string::npos) << text;
  EXPECT_NE(text.find("0.3::blocked(s13).\n"), std::string::npos) << text;  // the prior
  auto j = nlohmann::json::parse(sp::to_json(g));
  bool grouped = false;
  for (auto& a : j) grouped = grouped || (a["atom"] == "material(b17,stone)" && a["group"] == "material(b17)");
  EXPECT_TRUE(grouped);
  // Catalogue mode: the catalogue's values with probability 1; no material for a distractor.
  o.mode = sp::GroundingMode::catalogue;
  o.catalogue = &env().cat;
  o.distractors = {17};
  text = sp::to_problog(sp::ground({b}, {}, o));
  EXPECT_NE(text.find("1::color(b17,red) :- block(b17).\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("material("), std::string::npos) << text;
}

TEST(Calibration, FitsOnRenderedSetsAndRoundTrips) {
  sp::Detector det(env().world, env().cat);
  sp::CalibrationSetOptions o;
  o.scenes = 6;
  o.seed = 5;
  auto train = sp::make_calibration_set(env().world, env().cat, det, o);
  o.seed = 6;
  auto fit = sp::make_calibration_set(env().world, env().cat, det, o);
  ASSERT_FALSE(train.faces.empty());
  bool have_negative = false;
  for (auto& d : train.detections) have_negative = have_negative || !d.correct;
  for (auto& d : fit.detections) have_negative = have_negative || !d.correct;
  EXPECT_TRUE(have_negative) << "near-miss clutter should produce wrong detections";
  // Every label needs a sample: add the missing ones from more scenes when a tiny set lacks one.
  auto c = sp::fit_calibration(env().world, env().cat, train, fit);
  EXPECT_TRUE(c.det_fitted);
  auto d = sp::Calibration::from_json(c.to_json());
  EXPECT_EQ(d.to_json(), c.to_json());
  EXPECT_THROW(sp::Calibration::from_json("{}", "x.json"), sp::PerceptionError);
}

TEST(Perceiver, DefaultCalibrationGroundsANoiseFreeStateScene) {
  sp::Perceiver perc(kData);
  sp::SceneSpec spec;
  spec.kind = sp::SceneKind::state;
  auto s = sp::render_scene(perc.world(), perc.catalogue(), spec, 11);
  auto r = perc.perceive(s.image, s.camera);
  std::string text = sp::to_problog(r.grounding);
  EXPECT_NE(text.find("::at(b0,s22,z1)."), std::string::npos) << text;
  EXPECT_NE(text.find("::at(b49,s22,z4)."), std::string::npos) << text;
  EXPECT_NE(text.find("::blocked(s12)."), std::string::npos) << text;
  for (auto& o : r.sites) {
    if (o.site == "s12" || o.site == "s32") {
      EXPECT_GT(o.p_blocked, 0.5) << o.site;
    } else if (o.seen) {
      EXPECT_LT(o.p_blocked, 0.5) << o.site;
    }
  }
}

// The acceptance's noise-free case: every material right and confident (the planner needs all
// nine towers' blocks), and a free site in full view confidently free.
TEST(Perceiver, NoiseFreeWorkspaceMaterialsAndFreeSitesAreConfident) {
  sp::Perceiver perc(kData);
  for (uint64_t seed : {61, 62, 63}) {
    sp::SceneSpec spec;
    auto s = sp::render_scene(perc.world(), perc.catalogue(), spec, seed);
    auto r = perc.perceive(s.image, s.camera);
    int checked = 0;
    for (const sp::PerceivedBlock& b : r.blocks) {
      const sp::TrueBlock* t = nullptr;
      for (const sp::TrueBlock& x : s.blocks)
        if (x.id == b.det.id) t = &x;
      if (!t || b.p_correct < 0.5) continue;
      const sp::Distribution& d = b.attrs[size_t(sp::Attribute::material)];
      const std::string truth = t->distractor ? "none" : perc.catalogue().find(b.det.id)->material;
      EXPECT_EQ(d.labels[d.argmax()], truth) << "seed " << seed << " b" << b.det.id;
      if (!t->distractor) {
        EXPECT_GT(d.p[d.argmax()], 0.95) << "seed " << seed << " b" << b.det.id;
      }
      ++checked;
    }
    EXPECT_EQ(checked, 12) << seed;
    for (const sp::SiteObservation& o : r.sites) {
      const bool blocked = std::find(s.blocked.begin(), s.blocked.end(), o.site) != s.blocked.end();
      ASSERT_TRUE(o.seen) << o.site;
      if (blocked) EXPECT_GT(o.p_blocked, 0.9) << o.site;
      else EXPECT_LT(o.p_blocked, 0.01) << o.site;
    }
  }
}

// A site hidden behind detected faces is not confidently free, and the visible share and the
// registration come out as documented.
TEST(Perceiver, SiteViewMeasuresCoverAndRegistration) {
  sp::Perceiver perc(kData);
  sp::SceneSpec spec;
  auto s = sp::render_scene(perc.world(), perc.catalogue(), spec, 61);
  auto dets = perc.detector().detect(s.image, s.camera);
  for (const sp::Site& site : perc.world().sites) {
    auto v = sp::site_view(perc.world(), s.image, s.camera, site.name, {});
    ASSERT_TRUE(v) << site.name;
    EXPECT_DOUBLE_EQ(v->visible, 1.0);
    EXPECT_GT(v->registered, 0.1) << site.name;  // the outline is where the site projects
    auto m = sp::site_marker_fraction(perc.world(), s.image, s.camera, site.name);
    ASSERT_TRUE(m);
    EXPECT_DOUBLE_EQ(*m, v->marker_fraction);
  }
  // Every detected face laid over one site: all of it covered.
  sp::Detection big = dets.at(0);
  const sp::Site& s22 = *perc.world().find_site("s22");
  double u = 0, w = 0;
  ASSERT_TRUE(s.camera.project({s22.center[0], s22.center[1], 0}, u, w));
  big.H = {400, 0, u, 0, 400, w, 0, 0, 1};  // a huge face centred on the site
  auto v = sp::site_view(perc.world(), s.image, s.camera, "s22", {big});
  ASSERT_TRUE(v);
  EXPECT_EQ(v->visible, 0.0);
  const auto& cal = perc.calibration();
  EXPECT_GT(cal.p_blocked(0, 0, v->registered), 2 * cal.p_blocked(0, 1, 0.3));
}

// A camera that is not what it is believed to be: re-registered on the sites' outlines, the
// sites' views line up again and plain markers are seen; a camera that is right is kept.
TEST(Perceiver, RegistersTheCameraOnTheSitesOutlines) {
  sp::Perceiver perc(kData);
  sp::SceneSpec spec;
  spec.task = perc.world().default_task;
  spec.task.state.clear();
  spec.task.blocked = {"s12", "s23"};
  auto clean = sp::render_scene(perc.world(), perc.catalogue(), spec, 3);
  const sp::Camera same = sp::register_on_sites(perc.world(), clean.image, clean.nominal_camera, {});
  EXPECT_EQ(same.fx, clean.nominal_camera.fx);
  EXPECT_EQ(same.cx, clean.nominal_camera.cx);
  EXPECT_EQ(same.look_at, clean.nominal_camera.look_at);
  // Jitter (the camera turned and moved) and tagsize (another focal length, found to 2%).
  for (const char* noise : {"jitter=2", "tagsize=1"}) {
    int registered = 0, seen_blocked = 0, tried = 0;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      spec.noise = sp::parse_noise(noise);
      auto s = sp::render_scene(perc.world(), perc.catalogue(), spec, seed);
      auto dets = perc.detector().detect(s.image, s.nominal_camera);
      const sp::Camera reg = sp::register_on_sites(perc.world(), s.image, s.nominal_camera, dets);
      double before = 0, after = 0;
      for (const sp::Site& site : perc.world().sites) {
        auto a = sp::site_view(perc.world(), s.image, s.nominal_camera, site.name, dets);
        auto b = sp::site_view(perc.world(), s.image, reg, site.name, dets);
        if (a && b) before += a->registered, after += b->registered;
      }
      ++tried;
      registered += after > before + 0.3;  // summed over the nine sites, each about 0.27 when aligned
      if (std::string(noise) == "tagsize=1") {
        EXPECT_NEAR(reg.fx / s.camera.fx, 1.0, 0.02) << seed;
      }
      for (const auto& o : perc.observe_sites(s.image, s.nominal_camera, dets))
        if (o.site == "s12" || o.site == "s23") seen_blocked += o.p_blocked > 0.5;
    }
    EXPECT_GE(registered, tried - 1) << noise;
    EXPECT_GE(seen_blocked, 2 * tried - 1) << noise << ": plain markers";
  }
}

// Scenes with spares: look-alike distractors and faint or partly hidden markers are drawn as
// the task says, deterministically, and the marker model sees what plain colour tests miss.
TEST(Render, SparesScenesAreDeterministicAndFaintMarkersAreNotFree) {
  sp::Perceiver perc(kData);
  sp::SceneSpec spec;
  spec.task = perc.world().default_task;
  spec.task.state.clear();
  spec.task.blocked = {"s12", "s32", "s21"};
  spec.task.markers = {{"s12", 0.35, 0, 0}, {"s32", 1, 0.6, 0.8}};  // faint; partly hidden; s21 plain
  spec.task.lookalikes = {{spec.task.distractors.at(0), "stone", 0.4}};
  auto a = sp::render_scene(perc.world(), perc.catalogue(), spec, 5), b = sp::render_scene(perc.world(), perc.catalogue(), spec, 5);
  ASSERT_EQ(a.image.size(), b.image.size());
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.truth_json(), b.truth_json());
  auto truth = nlohmann::json::parse(a.truth_json());
  EXPECT_EQ(truth.at("lookalikes").size(), 1u);
  EXPECT_EQ(truth.at("markers").size(), 2u);
  // The look-alike's face differs from the plain one it would be.
  sp::SceneSpec plain = spec;
  plain.task.lookalikes.clear();
  EXPECT_GT(cv::norm(a.image, sp::render_scene(perc.world(), perc.catalogue(), plain, 5).image, cv::NORM_L1), 0.0);
  auto r = perc.perceive(a.image, a.camera);
  double free_max = 0;
  std::map<std::string, double> pb;
  for (const sp::SiteObservation& o : r.sites) {
    pb[o.site] = o.p_blocked;
    if (o.seen && std::find(spec.task.blocked.begin(), spec.task.blocked.end(), o.site) == spec.task.blocked.end())
      free_max = std::max(free_max, o.p_blocked);
  }
  EXPECT_LT(free_max, 0.05);
  EXPECT_GT(pb["s21"], 0.9);                    // plain
  EXPECT_GT(pb["s12"], std::max(0.2, 10 * free_max));  // faint
  EXPECT_GT(pb["s32"], std::max(0.2, 10 * free_max));  // partly hidden
}

TEST(Cli, PerceiveSurvivesBadFiles) {
  fs::path dir = scratch("bad");
  sp::SceneSpec spec;
  auto s = sp::render_scene(env().world, env().cat, spec, 4);
  ASSERT_TRUE(cv::imwrite((dir / "a_good.png").string(), s.image));
  std::vector<uint8_t> png;
  cv::imencode(".png", s.image, png);
  {
    std::ofstream((dir / "b_truncated.png").string(), std::ios::binary).write(reinterpret_cast<const char*>(png.data()), 600);
    std::ofstream((dir / "c_empty.png").string(), std::ios::binary);
    std::ofstream((dir / "d_text.jpg").string()) << "this is not a JPEG\n";
    std::ofstream((dir / "notes.txt").string()) << "not an image extension: skipped\n";
  }
  ASSERT_TRUE(cv::imwrite((dir / "e_one.png").string(), cv::Mat(1, 1, CV_8UC3, cv::Scalar(1, 2, 3))));
  {
    // A 20000x20000 PNG header (the data is never decoded).
    cv::Mat small(2, 2, CV_8UC1, cv::Scalar(0));
    std::vector<uint8_t> h;
    cv::imencode(".png", small, h);
    for (int k = 0; k < 2; ++k) {
      uint32_t v = 20000;
      for (int i = 0; i < 4; ++i) h[size_t(16 + 4 * k + i)] = uint8_t(v >> (24 - 8 * i));
    }
    std::ofstream((dir / "f_huge.png").string(), std::ios::binary).write(reinterpret_cast<const char*>(h.data()), long(h.size()));
  }
  {
    // A valid image of several MB (more than the header that is read first).
    cv::Mat big(1500, 2000, CV_8UC3);
    cv::randu(big, cv::Scalar::all(0), cv::Scalar::all(255));
    ASSERT_TRUE(cv::imwrite((dir / "g_big.jpg").string(), big, {cv::IMWRITE_JPEG_QUALITY, 95}));
    ASSERT_GT(fs::file_size(dir / "g_big.jpg"), size_t(1) << 20);
  }
  fs::path out = dir / "atoms.jsonl";
  std::string cmd = std::string(STRATA_CLI) + " perceive " + dir.string() + " --out " + out.string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(out);
  std::vector<nlohmann::json> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_TRUE(lines[0].contains("detections"));
  EXPECT_GE(lines[0]["detections"].size(), 12u);
  for (size_t i = 1; i < 4; ++i) EXPECT_TRUE(lines[i].contains("error")) << lines[i].dump();
  EXPECT_TRUE(lines[4].contains("detections")) << lines[4].dump();  // 1x1 is a valid, empty image
  ASSERT_TRUE(lines[5].contains("error"));
  EXPECT_NE(lines[5]["error"].get<std::string>().find("max-pixels"), std::string::npos);
  EXPECT_TRUE(lines[6].contains("detections")) << lines[6].dump();
  // Over a lower limit the big one is refused too.
  cmd = std::string(STRATA_CLI) + " perceive " + (dir / "g_big.jpg").string() + " --max-pixels 1000000 --out " +
        out.string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in2(out);
  std::string l2;
  ASSERT_TRUE(std::getline(in2, l2));
  EXPECT_NE(nlohmann::json::parse(l2).value("error", "").find("max-pixels"), std::string::npos) << l2;
  fs::remove_all(dir);
}

TEST(Calibration, ShippedCalibrationIsCalibratedOnAHeldOutMixedNoiseSet) {
  // Scenes of seeds that the shipped calibration (strata calibrate --seed 1: sets 3, 4, 5) never saw.
  sp::Perceiver perc(kData);
  sp::CalibrationSetOptions o;
  o.scenes = 90;
  o.seed = 1001;
  auto test = sp::make_calibration_set(perc.world(), perc.catalogue(), perc.detector(), o);
  auto rel = sp::reliability(perc.calibration(), test);
  ASSERT_EQ(rel.size(), 5u);  // detection, the three attributes, blocked sites
  ASSERT_EQ(rel[4].target, "blocked");
  EXPECT_TRUE(perc.calibration().marker_fitted);
  EXPECT_GT(rel[4].y.size(), 100u);
  EXPECT_LE(sp::ece_equal_mass(rel[4].p_cal, rel[4].y), 0.05) << "blocked";
  rel.pop_back();
  size_t wrong = 0;
  for (int y : rel[0].y) wrong += !y;
  EXPECT_GT(wrong, 20u) << "the held-out set needs wrong detections";
  EXPECT_LE(sp::ece_equal_mass(rel[0].p_cal, rel[0].y), 0.03) << "detection";
  EXPECT_LT(sp::nll(rel[0].p_cal, rel[0].y), sp::nll(rel[0].p_raw, rel[0].y)) << "detection";
  for (size_t a = 1; a < rel.size(); ++a) {
    EXPECT_GT(rel[a].y.size(), 300u);
    EXPECT_LE(sp::ece_equal_mass(rel[a].p_cal, rel[a].y), 0.05) << rel[a].target;
  }
}

TEST(Calibration, PlainTasksMapsAreCalibratedOnHeldOutPlainScenes) {
  // Plain tasks' scenes (no look-alike distractors) of seeds the shipped calibration never saw:
  // the plain population's maps are calibrated there, and no worse than the default maps.
  sp::Perceiver perc(kData);
  sp::CalibrationSetOptions o;
  o.scenes = 60;
  o.seed = 1002;
  o.plain = true;
  auto test = sp::make_calibration_set(perc.world(), perc.catalogue(), perc.detector(), o);
  auto plain = sp::reliability(perc.calibration(), test, true);
  auto spares = sp::reliability(perc.calibration(), test, false);
  ASSERT_EQ(plain.size(), 5u);
  double sum_plain = 0, sum_spares = 0;
  for (size_t a = 1; a < 4; ++a) {
    const double ep = sp::ece_equal_mass(plain[a].p_cal, plain[a].y), es = sp::ece_equal_mass(spares[a].p_cal, spares[a].y);
    EXPECT_GT(plain[a].y.size(), 200u);
    EXPECT_LE(ep, 0.05) << plain[a].target;
    sum_plain += ep, sum_spares += es;
  }
  EXPECT_LE(sum_plain, sum_spares + 0.01);
  // The maps round-trip, and a plain map of the wrong size is refused.
  const auto& mm = perc.calibration().attributes.model(sp::Attribute(2));
  ASSERT_FALSE(mm.top_map_plain.empty());
  auto j = nlohmann::json::parse(perc.calibration().to_json());
  EXPECT_EQ(sp::Calibration::from_json(j.dump()).to_json(), perc.calibration().to_json());
  bool cut = false;
  for (auto& [name, m] : j["attributes"].items())
    if (m.is_object() && m.contains("top_map_plain") && !cut) m["top_map_plain"].erase(0), cut = true;
  ASSERT_TRUE(cut);
  EXPECT_THROW(sp::Calibration::from_json(j.dump(), "c.json"), sp::PerceptionError);
}

namespace {
std::vector<nlohmann::json> perceive_lines(const fs::path& input, const fs::path& out, const std::string& extra = "") {
  std::string cmd = std::string(STRATA_CLI) + " perceive " + input.string() + " --out " + out.string() + " " + extra +
                    " 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out);
  std::vector<nlohmann::json> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
  return lines;
}
}  // namespace

TEST(Cli, PerceiveWritesTheIssuesFieldsExactly) {
  fs::path dir = scratch("fields");
  sp::SceneSpec spec;
  spec.kind = sp::SceneKind::state;
  auto s = sp::render_scene(env().world, env().cat, spec, 21);
  ASSERT_TRUE(cv::imwrite((dir / "state.png").string(), s.image));
  auto lines = perceive_lines(dir / "state.png", dir / "atoms.jsonl");
  ASSERT_EQ(lines.size(), 1u);
  const auto& l = lines[0];
  std::set<std::string> keys;
  for (auto& [k, v] : l.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"image", "detections", "atoms"}));
  EXPECT_EQ(l["image"], (dir / "state.png").string());
  ASSERT_GE(l["detections"].size(), s.blocks.size());
  bool on_grid = false;
  for (auto& d : l["detections"]) {
    std::set<std::string> dk;
    for (auto& [k, v] : d.items()) dk.insert(k);
    EXPECT_EQ(dk, (std::set<std::string>{"id", "hamming", "margin", "p_correct", "site", "level"})) << d.dump();
    EXPECT_EQ(d["site"].is_null(), d["level"].is_null()) << d.dump();
    on_grid = on_grid || !d["site"].is_null();
    double p = d["p_correct"];
    EXPECT_TRUE(p >= 0 && p <= 1);
  }
  EXPECT_TRUE(on_grid);
  bool grouped = false, at = false;
  for (auto& a : l["atoms"]) {
    for (auto& [k, v] : a.items()) EXPECT_TRUE(k == "atom" || k == "p" || k == "group") << a.dump();
    grouped = grouped || a.contains("group");
    at = at || a["atom"].get<std::string>().rfind("at(", 0) == 0;
  }
  EXPECT_TRUE(grouped);
  EXPECT_TRUE(at);
  // --emit problog prints the fragment: block/1 facts, ADs conditioned on block/1, blocked/1, at/3.
  std::string cmd = std::string(STRATA_CLI) + " perceive " + (dir / "state.png").string() + " --out " +
                    (dir / "b.jsonl").string() + " --emit problog > " + (dir / "frag.pl").string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "frag.pl");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string frag = ss.str();
  EXPECT_NE(frag.find("::block(b0).\n"), std::string::npos) << frag;
  EXPECT_NE(frag.find("::material(b0,stone)"), std::string::npos) << frag;
  EXPECT_NE(frag.find(" :- block(b0).\n"), std::string::npos) << frag;
  EXPECT_NE(frag.find("::blocked(s12).\n"), std::string::npos) << frag;
  EXPECT_NE(frag.find("::at(b0,s22,z1).\n"), std::string::npos) << frag;
  fs::remove_all(dir);
}

TEST(Cli, PerceiveDetectsOpenCvArucoAprilTags) {
#ifndef STRATA_HAVE_ARUCO
  GTEST_SKIP() << "OpenCV's aruco module is not installed (libopencv-contrib-dev)";
#else
  // Markers from OpenCV's own AprilTag 36h11 dictionary (its bit table, its drawing), on a plain
  // background, one of them rotated and one scaled down; plus one id outside the catalogue.
  fs::path dir = scratch("aruco");
  auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  const std::vector<int> ids = {3, 17, 42, 59, 300};
  cv::Mat page(480, 640, CV_8UC1, cv::Scalar(235));
  const std::vector<cv::Point> at = {{40, 40}, {250, 40}, {460, 60}, {60, 270}, {330, 280}};
  const std::vector<int> side = {150, 140, 120, 100, 140};
  for (size_t i = 0; i < ids.size(); ++i) {
    cv::Mat m;
    cv::aruco::drawMarker(dict, ids[i], side[i], m, 1);
    cv::Mat quiet(m.rows + side[i] / 4, m.cols + side[i] / 4, CV_8UC1, cv::Scalar(255));
    m.copyTo(quiet(cv::Rect(side[i] / 8, side[i] / 8, m.cols, m.rows)));
    if (i == 1) {
      cv::Mat r = cv::getRotationMatrix2D(cv::Point2f(float(quiet.cols) / 2, float(quiet.rows) / 2), 30, 0.8);
      cv::warpAffine(quiet, quiet, r, quiet.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(235));
    }
    quiet.copyTo(page(cv::Rect(at[i], quiet.size())));
  }
  cv::Mat colour;
  cv::cvtColor(page, colour, cv::COLOR_GRAY2BGR);
  ASSERT_TRUE(cv::imwrite((dir / "aruco.png").string(), colour));
  ASSERT_TRUE(cv::imwrite((dir / "aruco_grey.pgm").string(), page));
  auto lines = perceive_lines(dir, dir / "atoms.jsonl");
  ASSERT_EQ(lines.size(), 2u);
  for (auto& l : lines) {
    ASSERT_TRUE(l.contains("detections")) << l.dump();
    std::set<int> got;
    for (auto& d : l["detections"]) {
      got.insert(d["id"].get<int>());
      EXPECT_EQ(d["hamming"], 0) << d.dump();
    }
    EXPECT_EQ(got, (std::set<int>{3, 17, 42, 59})) << l.dump();
  }
  fs::remove_all(dir);
#endif
}
