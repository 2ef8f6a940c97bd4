#include "protocols/pairs.hpp"
#include "protocols/stimulus_spec.hpp"
#include "protocol_test_support.hpp"
#include "support/run_command.hpp"

#include "core/file_io.hpp"
#include "core/rng.hpp"
#include "core/sha256.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <set>

using namespace apparatus;
using namespace apparatus::protocols;
using apparatus::test::loadText;
using apparatus::test::problemsOf;
using apparatus::test::sourcePath;
using apparatus::test::testOptions;
using apparatus::test::tinyProtocol;

namespace fs = std::filesystem;

TEST_CASE("the shipped protocols are valid", "[protocols][shipped]") {
  for (const char* name : {"hazy-gloss-rating", "warp-sharpness-2afc", "scratched-metal-rating"}) {
    INFO(name);
    Protocol p = load(sourcePath(std::string("protocols/") + name + ".yaml"), testOptions());
    CHECK(p.name == name);
    CHECK(p.hash.size() == 64);
    CHECK(!expand(p).empty());
  }
}

TEST_CASE("the hazy-gloss protocol is the seed's study", "[protocols][shipped]") {
  Protocol p = load(sourcePath("protocols/hazy-gloss-rating.yaml"), testOptions());
  std::vector<StimulusSpec> stimuli = expand(p);
  REQUIRE(stimuli.size() == 25);
  const double alphaW[] = {0.0833, 0.1125, 0.1417, 0.1708, 0.2};
  for (std::size_t i = 0; i < stimuli.size(); ++i) {
    const StimulusSpec& s = stimuli[i];
    const HazyGlossSpec& m = s.stimulus.material.hazyGloss;
    double ratio = double(i % 5 + 1) / 6.0;
    CHECK(s.index == i);
    CHECK(s.stimulus.material.model == MaterialModel::HazyGloss);
    CHECK(m.alphaN == 0.0396);
    CHECK(m.alphaW == alphaW[i / 5]);                     // first variable varies slowest
    CHECK(s.space.at("ratio_n") == Approx(ratio).epsilon(1e-14));
    CHECK(m.kN == Approx(ratio * 0.95).epsilon(1e-14));
    CHECK(m.kN + m.kW == Approx(0.95).epsilon(1e-14));
    CHECK(m.fresnel.eta == 0.145);
    CHECK(m.fresnel.k == 3.19);
    CHECK(s.stimulus.shape.kind == ShapeKind::Blob);
    CHECK(s.stimulus.animation.kind == AnimationKind::Rock);
    CHECK(s.stimulus.lighting.envmap.written == "assets/envmaps/venice.exr");
    CHECK(fs::exists(s.stimulus.lighting.envmap.resolved));
    CHECK(s.derived.at("k_total") == 0.95);
    CHECK(s.seed == core::deriveSeed(p.seed, s.id));
  }
  const ExperimentSpec& e = p.experiment;
  CHECK(e.task == TaskKind::Rating);
  REQUIRE(e.scales.size() == 6);
  std::vector<std::string> pairs;
  for (const auto& s : e.scales) pairs.push_back(s.left + "/" + s.right);
  CHECK(pairs == std::vector<std::string>{"glossy/matte", "sharp/blurry", "not hazy/hazy",
                                          "polished/unpolished", "low friction/high friction",
                                          "not coated/varnished/coated/varnished"});
  CHECK(e.repetitions == 2);
}

TEST_CASE("stimulus ids are stable: slug of the coordinates plus a hash of the parameters",
          "[protocols][expand]") {
  Protocol p = load(sourcePath("protocols/hazy-gloss-rating.yaml"), testOptions());
  std::vector<StimulusSpec> stimuli = expand(p);
  // Recorded once; any change here changes every stimulus set made from this protocol.
  CHECK(stimuli.front().id == "alpha_w-0.0833_ratio_n-0.1667-7319e511");
  CHECK(stimuli[7].id == "alpha_w-0.1125_ratio_n-0.5-dfbc7bc0");
  CHECK(stimuli.back().id == "alpha_w-0.2_ratio_n-0.8333-b56e79e1");
  std::set<std::string> ids;
  for (const auto& s : stimuli) {
    ids.insert(s.id);
    CHECK(s.id.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789._-") == std::string::npos);
    CHECK(s.id.substr(s.id.size() - 8) == core::sha256Hex(s.params.dump()).substr(0, 8));
  }
  CHECK(ids.size() == 25);
  // Expanding again (a fresh load) gives the same ids and seeds.
  std::vector<StimulusSpec> again =
      expand(load(sourcePath("protocols/hazy-gloss-rating.yaml"), testOptions()));
  for (std::size_t i = 0; i < stimuli.size(); ++i) {
    CHECK(again[i].id == stimuli[i].id);
    CHECK(again[i].seed == stimuli[i].seed);
  }
}

TEST_CASE("formatting does not change the protocol hash or the ids; content does",
          "[protocols][hash]") {
  std::string original = core::readFile(sourcePath("protocols/hazy-gloss-rating.yaml"));
  Protocol a = load(sourcePath("protocols/hazy-gloss-rating.yaml"), testOptions());
  // The same study, written differently: flow style, no comments, other key order, other
  // number spellings and expression spacing, a default written out.
  std::string rewritten = R"(name: "hazy-gloss-rating"
apparatus: 1.0
title: 'Hazy gloss rating study'
description: "Two-lobe hazy gloss (narrow alpha_n = 0.0396 plus a wide lobe), 5 wide-lobe roughnesses x 5 lobe ratios, k_n + k_w = 0.95 with silver Fresnel, rated on six scales, 2 repetitions. The seed's study ran 14 participants.\n"
seed: 20170601
display: {background: 0.50, stimulus_deg: 1e1, viewing_distance_cm: 57}
experiment:
  texts:
    end: "Thank you! The session is complete."
    break: Take a short break.
    practice: The first three objects are for practice.
    instructions: "You will see objects made of different shiny materials, rocking back and forth.\nRate each material on the six scales by moving the sliders; every slider must be set\nbefore you can continue. Press space to go on.\n"
  keys: {next: space, left: f}
  durations: {iti_ms: 500, fixation_ms: 500, presentation_ms: 0}
  breaks: {min_seconds: 10, every: 25}
  practice: {selection: random, trials: 3}
  order: shuffle
  blocks: {kind: repetition}
  repetitions: 2
  scales:
  - name: matte
    left: glossy
    right: matte
  - {name: blurry, left: sharp, right: blurry}
  - {name: hazy, left: not hazy, right: hazy}
  - {name: unpolished, left: polished, right: unpolished}
  - {name: friction, left: low friction, right: high friction}
  - {name: coated, left: not coated/varnished, right: coated/varnished}
  task: rating
stimuli:
  tonemap: {percentile_to: 0.9, percentile: 99.5, exposure: set-percentile, kind: linear}
  render: {max_spp: 1024, noise: 0.5, size: 512}
  animation: {fps: 24, frames: 48, amplitude_deg: 20, kind: rock}
  camera: {fill: 0.8}
  lighting: {envmap: assets/envmaps/venice.exr, kind: envmap}
  shape: {detail: 3, bumpiness: 0.25, seed: 3, kind: blob}
  material:
    k_w: ( 1-ratio_n )*k_total
    k_n: ratio_n*k_total
    fresnel: {k: 3.190, eta: 1.45e-1}
    alpha_w: alpha_w
    alpha_n: 3.96e-2
    model: hazy-gloss
  define: {k_total: 0.950}
  space:
    alpha_w: [0.0833, 0.1125, 0.1417, 0.1708, 0.20]
    ratio_n: {from: 1/6, to: 5/6, steps: 5}
)";
  Protocol b = loadText(rewritten, sourcePath("protocols"));
  CHECK(canonicalJson(b).dump() == canonicalJson(a).dump());
  CHECK(b.hash == a.hash);
  std::vector<StimulusSpec> sa = expand(a), sb = expand(b);
  REQUIRE(sa.size() == sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) CHECK(sa[i].id == sb[i].id);

  // A change of content changes the hash, and the ids of the stimuli it affects.
  std::string changed = original;
  changed.replace(changed.find("alpha_n: 0.0396"), 15, "alpha_n: 0.0400");
  Protocol c = loadText(changed, sourcePath("protocols"));
  CHECK(c.hash != a.hash);
  CHECK(expand(c)[0].id != sa[0].id);
  // An experiment-only change alters the hash but not the stimulus ids.
  std::string reps = original;
  reps.replace(reps.find("repetitions: 2"), 14, "repetitions: 3");
  Protocol d = loadText(reps, sourcePath("protocols"));
  CHECK(d.hash != a.hash);
  CHECK(expand(d)[0].id == sa[0].id);
}

TEST_CASE("ranges, log ranges, zip and points expand in the documented order",
          "[protocols][expand]") {
  Protocol lin = loadText(tinyProtocol("  space:\n    x: {from: 0, to: 1, steps: 5}\n",
                                       "{model: lambertian, albedo: x}"));
  std::vector<double> xs;
  for (const auto& s : expand(lin)) xs.push_back(s.space.at("x"));
  CHECK(xs == std::vector<double>{0, 0.25, 0.5, 0.75, 1});

  Protocol log =
      loadText(tinyProtocol("  space:\n    x: {from: 0.01, to: 1, steps: 3, spacing: log}\n",
                            "{model: lambertian, albedo: x}"));
  std::vector<double> ls;
  for (const auto& s : expand(log)) ls.push_back(s.space.at("x"));
  CHECK(ls == std::vector<double>{0.01, 0.1, 1});  // exact after 12-digit rounding

  Protocol zip =
      loadText(tinyProtocol("  space:\n    a: [0.1, 0.2, 0.3]\n    b: [0.5, 0.6]\n    c: [0.7, "
                            "0.8, 0.9]\n    zip: [a, c]\n",
                            "{model: lambertian, albedo: [a, b, c]}"));
  std::vector<StimulusSpec> z = expand(zip);
  REQUIRE(z.size() == 6);  // (a,c) zipped: 3 levels, crossed with b: 2 levels
  CHECK(z[0].space == std::map<std::string, double>{{"a", 0.1}, {"b", 0.5}, {"c", 0.7}});
  CHECK(z[1].space == std::map<std::string, double>{{"a", 0.1}, {"b", 0.6}, {"c", 0.7}});
  CHECK(z[2].space == std::map<std::string, double>{{"a", 0.2}, {"b", 0.5}, {"c", 0.8}});
  CHECK(z[5].stimulus.material.lambertian.albedo == std::array<double, 3>{0.3, 0.6, 0.9});

  Protocol pts = loadText(tinyProtocol(
      "  space:\n    object: [1, 2]\n    points:\n      - {alpha: 0, gamma: 2}\n"
      "      - {alpha: -1, gamma: 2}\n      - {alpha: 1, gamma: 8}\n",
      "{model: lambertian}"));
  std::vector<StimulusSpec> pp = expand(pts);
  REQUIRE(pp.size() == 6);
  CHECK(pp[0].space == std::map<std::string, double>{{"object", 1}, {"alpha", 0}, {"gamma", 2}});
  CHECK(pp[2].space == std::map<std::string, double>{{"object", 1}, {"alpha", 1}, {"gamma", 8}});
  CHECK(pp[3].space.at("object") == 2);

  Protocol single = loadText(tinyProtocol());
  std::vector<StimulusSpec> one = expand(single);
  REQUIRE(one.size() == 1);
  CHECK(one[0].id.rfind("stimulus-", 0) == 0);
}

TEST_CASE("definitions and expressions resolve per point", "[protocols][expand]") {
  Protocol p = loadText(tinyProtocol(
      "  space:\n    r: [0.25, 0.75]\n  define:\n    total: 0.9\n    half: total / 2\n",
      "{model: hazy-gloss, alpha_n: 0.04, alpha_w: 0.04 + r / 10, k_n: r * total, k_w: half - r * "
      "total / 2}"));
  auto s = expand(p);
  REQUIRE(s.size() == 2);
  CHECK(s[1].derived.at("half") == 0.45);
  CHECK(s[1].stimulus.material.hazyGloss.alphaW == Approx(0.115).epsilon(1e-15));
  CHECK(s[1].stimulus.material.hazyGloss.kN == Approx(0.675).epsilon(1e-15));
  CHECK(s[1].stimulus.material.hazyGloss.kW == Approx(0.1125).epsilon(1e-15));
  REQUIRE(p.stimuli.bindings.size() == 3);
  CHECK(p.stimuli.bindings[1].path == "stimuli.material.k_n");
  CHECK(p.stimuli.bindings[1].expression == "r * total");
}

TEST_CASE("text variables fill file names and kinds", "[protocols][expand]") {
  test::TempDir dir("apparatus-protocols");
  fs::create_directories(dir / "photos/masks");
  for (const char* f :
       {"photos/pear.png", "photos/masks/pear.png", "photos/cup.png", "photos/masks/cup.png"})
    test::writeText(dir / f, "x");
  std::string text =
      "apparatus: 1\n"
      "name: photos\n"
      "stimuli:\n"
      "  space:\n"
      "    image: [pear, cup]\n"
      "    alpha: [-1, 0, 1]\n"
      "  source: {image: \"photos/${image}.png\", mask: \"photos/masks/${image}.png\"}\n"
      "  manipulations:\n"
      "    - {kind: flow-warp, alpha: alpha, mask: alpha}\n"
      "experiment:\n"
      "  task: 2afc\n"
      "  question: Which looks sharper?\n"
      "  pairs: {reference: {alpha: 0}}\n"
      "  correct: {choose: lower, variable: alpha}\n";
  Protocol p = loadText(text, dir.path());
  auto s = expand(p);
  REQUIRE(s.size() == 6);
  CHECK(s[0].labels.at("image") == "pear");
  CHECK(s[0].space.at("image") == 0);
  CHECK(s[3].space.at("image") == 1);
  REQUIRE(s[3].stimulus.source);
  CHECK(s[3].stimulus.source->image.written == "photos/cup.png");
  CHECK(s[3].stimulus.source->image.resolved == fs::weakly_canonical(dir / "photos/cup.png"));
  CHECK(s[3].stimulus.source->mask.written == "photos/masks/cup.png");
  CHECK(s[3].id.rfind("image-cup_alpha-m1-", 0) == 0);

  // A level whose file is missing is reported with the point it belongs to.
  fs::remove(dir / "photos/masks/cup.png");
  CHECK(problemsOf(text, dir.path()) ==
        "7:48 protocol.file-not-found file 'photos/masks/cup.png' does not exist (at image = cup, "
        "alpha = -1)\n");
}

TEST_CASE("files must stay inside the protocol's folder or assets/", "[protocols][paths]") {
  test::TempDir dir("apparatus-protocols");
  fs::create_directories(dir / "study");
  test::writeText(dir / "outside.obj", "v 0 0 0\n");
  test::writeText(dir / "study/inside.obj", "v 0 0 0\n");
  fs::create_symlink(dir / "outside.obj", dir / "study/link.obj");
  auto mesh = [](const std::string& file) {
    return "apparatus: 1\n"
           "name: m\n"
           "stimuli:\n"
           "  material: {model: lambertian}\n"
           "  shape: {kind: mesh, file: " +
           file +
           "}\n"
           "  lighting: {kind: procedural, preset: sky}\n"
           "experiment: {task: rating, scales: [{name: a, left: b, right: c}]}\n";
  };
  std::string study = dir / "study";
  CHECK(problemsOf(mesh("inside.obj"), study) == "ok");
  CHECK(problemsOf(mesh("../outside.obj"), study) ==
        "5:29 protocol.path-outside '../outside.obj' is outside the protocol's folder and the "
        "assets folder\n");
  // A symbolic link that leads outside is outside too.
  CHECK(problemsOf(mesh("link.obj"), study) ==
        "5:29 protocol.path-outside 'link.obj' is outside the protocol's folder and the assets "
        "folder\n");
  LoadOptions allow = testOptions();
  allow.allowOutsidePaths = true;
  Protocol p = loadFromString(mesh("../outside.obj"), "m.yaml", study, allow);
  CHECK(expand(p)[0].stimulus.shape.file.resolved == fs::weakly_canonical(dir / "outside.obj"));
  CHECK(problemsOf(mesh("inside.png"), study).find("protocol.file-not-found") != std::string::npos);
  CHECK(problemsOf(mesh("."), study).find("protocol.not-a-file") != std::string::npos);
  test::writeText(dir / "study/inside.stl", "solid");
  CHECK(problemsOf(mesh("inside.stl"), study) ==
        "5:29 protocol.file-type stimuli.shape.file = 'inside.stl' is not an OBJ or PLY mesh\n");
}

TEST_CASE("limits are checked before the work they bound", "[protocols][limits]") {
  test::TempDir dir("apparatus-protocols");
  // A file over 1 MiB is refused from its size alone.
  std::string big = tinyProtocol() + "# " + std::string(kMaxFileBytes, 'x') + "\n";
  test::writeText(dir / "big.yaml", big);
  try {
    load(dir / "big.yaml", testOptions());
    FAIL("a 1 MiB file loaded");
  } catch (const ProtocolError& e) {
    CHECK(e.diagnostics()[0].code == "protocol.too-large");
    CHECK(e.diagnostics()[0].message == "the file is " + std::to_string(big.size()) +
                                            " bytes; a protocol may have at most 1048576 bytes");
  }
  // 250 000 values in one list exceed the node budget.
  std::string list = "    x: [0";
  for (int i = 1; i < 250000; ++i) list += ",0";
  list += "]\n";
  std::string huge = tinyProtocol("  space:\n" + list);
  REQUIRE(huge.size() < kMaxFileBytes);
  std::string hugeProblem = problemsOf(huge);
  CHECK(hugeProblem.rfind("5:", 0) == 0);  // the line of the list, the column where it overflows
  CHECK(hugeProblem.find(" protocol.too-large the file holds more than 200000 values\n") !=
        std::string::npos);

  // A space of exactly a million points is accepted (not expanded here); one more is not.
  auto space = [](int steps) {
    return tinyProtocol(
        "  space:\n    a: {from: 0, to: 1, steps: 1000}\n    b: {from: 0, to: 1, steps: " +
            std::to_string(steps) + "}\n",
        "{model: lambertian, albedo: [a, b, 0.5]}");
  };
  auto start = std::chrono::steady_clock::now();
  Protocol million = loadText(space(1000));
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(million.stimuli.space.size() == 1000000);
  WARN("validating a 1,000,000-point space took " << seconds << " s");
  CHECK(problemsOf(space(1001)) ==
        "5:5 protocol.space-too-large the stimulus space has 1001000 points; at most 1000000 are "
        "allowed\n");
}

TEST_CASE("resolved parameters round-trip through JSON", "[protocols][json]") {
  for (const char* name : {"hazy-gloss-rating", "warp-sharpness-2afc", "scratched-metal-rating"}) {
    Protocol p = load(sourcePath(std::string("protocols/") + name + ".yaml"), testOptions());
    for (const auto& s : expand(p)) {
      StimulusParams back = stimulusParamsFromJson(s.params["stimulus"], s.id);
      CHECK(toJson(back).dump() == s.params["stimulus"].dump());
    }
  }
  CHECK_THROWS_AS(stimulusParamsFromJson(nlohmann::json::parse(R"({"manipulations": 3})"), "x"),
                  core::Error);
  // render.probe_table appears in the canonical form only when a protocol sets it, so the ids
  // of protocols that do not stay as they were.
  Protocol every =
      load(sourcePath("tests/data/protocols/good/rendered-every-key.yaml"), testOptions());
  for (const auto& s : expand(every)) {
    CHECK(s.params["stimulus"]["render"].value("probe_table", "") == "off");
    CHECK(toJson(stimulusParamsFromJson(s.params["stimulus"], s.id)).dump() ==
          s.params["stimulus"].dump());
  }
  Protocol hazy = load(sourcePath("protocols/hazy-gloss-rating.yaml"), testOptions());
  CHECK_FALSE(expand(hazy).front().params["stimulus"]["render"].contains("probe_table"));
  // The display's background is what the noise target is measured over: every stimulus takes
  // it, and it enters the canonical form (and the ids) only when it is not the default grey.
  const std::vector<StimulusSpec> grey = expand(hazy);
  CHECK(grey.front().stimulus.render.shownOver == 0.5);
  CHECK_FALSE(grey.front().params["stimulus"]["render"].contains("shown_over"));
  hazy.display.background = 0.25;
  const std::vector<StimulusSpec> darker = expand(hazy);
  REQUIRE(darker.size() == grey.size());
  for (std::size_t i = 0; i < darker.size(); ++i) {
    CHECK(darker[i].stimulus.render.shownOver == 0.25);
    CHECK(darker[i].params["stimulus"]["render"].value("shown_over", -1.0) == 0.25);
    CHECK(darker[i].id != grey[i].id);
    const StimulusParams back = stimulusParamsFromJson(darker[i].params["stimulus"], darker[i].id);
    CHECK(back.render.shownOver == 0.25);
    CHECK(toJson(back).dump() == darker[i].params["stimulus"].dump());
  }
  nlohmann::json outside = darker.front().params["stimulus"];
  outside["render"]["shown_over"] = 1.5;
  CHECK_THROWS_AS(stimulusParamsFromJson(outside, "x"), core::Error);
}

TEST_CASE("2AFC pairs follow the protocol's reference rule", "[protocols][pairs]") {
  Protocol p = load(sourcePath("protocols/warp-sharpness-2afc.yaml"), testOptions());
  std::vector<StimulusSpec> stimuli = expand(p);
  REQUIRE(stimuli.size() == 52);
  std::vector<std::map<std::string, double>> coords;
  for (const auto& s : stimuli) coords.push_back(s.space);
  std::vector<StimulusPair> pairs = formPairs(p.experiment, coords);
  REQUIRE(pairs.size() == 48);  // 4 objects x 12 warped versions
  for (const auto& pair : pairs) {
    const auto& ref = coords[pair.first];
    const auto& test = coords[pair.second];
    CHECK(ref.at("alpha") == 0);
    CHECK(ref.at("gamma") == 0.3);
    CHECK(ref.at("object") == test.at("object"));
    CHECK(test.at("alpha") != 0);
    // Lower alpha looks sharper: the warped image when alpha < 0, the original otherwise.
    CHECK(pair.expected == long(test.at("alpha") < 0 ? pair.second : pair.first));
  }
  ExperimentSpec all = p.experiment;
  all.pairs.kind = PairingKind::AllPairs;
  std::vector<std::map<std::string, double>> four(coords.begin(), coords.begin() + 4);
  CHECK(formPairs(all, four).size() == 6);
  CHECK_THROWS_AS(formPairs(p.experiment, {coords[1]}), core::Error);  // its reference is missing
  // A reference coordinate computed as -0 still finds its partners.
  std::vector<std::map<std::string, double>> negativeZero = coords;
  for (auto& c : negativeZero)
    if (c.at("alpha") == 0) c["alpha"] = -0.0;
  CHECK(formPairs(p.experiment, negativeZero).size() == 48);
}
