// Protocols that set every documented key: each value must land in its field.
#include "protocols/pairs.hpp"
#include "protocols/stimulus_spec.hpp"
#include "protocol_test_support.hpp"

#include <catch2/catch.hpp>

using namespace apparatus;
using namespace apparatus::protocols;

namespace {
std::string goodFile(const std::string& name) {
  return std::string(APPARATUS_TEST_DATA) + "/protocols/good/" + name;
}
}  // namespace

TEST_CASE("every key of a rendered protocol is read into its field", "[protocols][good]") {
  Protocol p = load(goodFile("rendered-every-key.yaml"), test::testOptions());
  CHECK(p.title == "Every key (rendered)");
  CHECK(p.seed == 42);
  std::vector<StimulusSpec> s = expand(p);
  REQUIRE(s.size() == 4);  // (gain, tilt) zipped: 2 levels x finish: 2
  CHECK(s[0].space == std::map<std::string, double>{{"gain", 0.5}, {"tilt", 10}, {"finish", 0}});
  CHECK(s[3].space == std::map<std::string, double>{{"gain", 2}, {"tilt", 20}, {"finish", 1}});
  CHECK(s[3].labels.at("finish") == "measured");

  const StimulusParams& x = s[3].stimulus;
  CHECK(x.material.model == MaterialModel::HazeEdit);
  CHECK(x.material.hazeEdit.base.alphaN == 0.03);
  CHECK(x.material.hazeEdit.base.alphaW == 0.15);
  CHECK(x.material.hazeEdit.base.kN == 0.45);
  CHECK(x.material.hazeEdit.base.kW == 0.4);
  CHECK(x.material.hazeEdit.base.fresnel.eta == 0.2);
  CHECK(x.material.hazeEdit.base.fresnel.k == 3.5);
  CHECK(x.material.hazeEdit.haloGain == 2);
  CHECK(x.shape.kind == ShapeKind::Blob);
  CHECK(x.shape.seed == 11);
  CHECK(x.shape.bumpiness == 0.4);
  CHECK(x.shape.detail == 4);
  CHECK(x.shape.sizeCm == 12);
  CHECK(x.shape.rotateDeg == std::array<double, 3>{20, 5, 0});
  CHECK(x.lighting.kind == LightingKind::Procedural);
  CHECK(x.lighting.preset == ProceduralPreset::Sky);
  CHECK(x.lighting.rotateDeg == 30);
  CHECK(x.lighting.intensity == 2);
  CHECK(x.camera.kind == CameraKind::Perspective);
  CHECK(x.camera.fovDeg == 40);
  CHECK(x.camera.fill == 0.7);
  CHECK(x.camera.elevationDeg == 15);
  CHECK(x.camera.azimuthDeg == 10);
  CHECK(x.animation.kind == AnimationKind::Rock);
  CHECK(x.animation.frames == 24);
  CHECK(x.animation.fps == 30);
  CHECK(x.animation.amplitudeDeg == 15);
  CHECK(x.render.width == 320);
  CHECK(x.render.height == 240);
  CHECK(x.render.noise == 1);
  CHECK(x.render.minSpp == 8);
  CHECK(x.render.maxSpp == 256);
  CHECK(x.render.maxDepth == 6);
  CHECK(x.render.filter == PixelFilter::Box);
  CHECK(x.render.probeTable == ProbeTableUse::Off);
  CHECK(x.tonemap.kind == ToneMapKind::Reinhard);
  CHECK(x.tonemap.exposureMode == ExposureMode::Fixed);
  CHECK(x.tonemap.exposure == 1.5);
  CHECK(x.tonemap.whitePoint == 8);
  CHECK(x.tonemap.pngBits == 16);
  REQUIRE(x.manipulations.size() == 4);
  CHECK(x.manipulations[0].kind == ManipulationKind::HaloGain);
  CHECK(x.manipulations[0].haloGain.gain == 2);
  const FlowWarpSpec& w = x.manipulations[1].flowWarp;
  CHECK(w.alpha == -0.5);
  CHECK(w.gamma == 1.2);
  CHECK(w.mask == WarpMask::File);
  CHECK(w.maskFile.written == "files/pattern.png");
  CHECK(w.estimator == WarpEstimator::Mls);
  const SurfaceFlowSpec& f = x.manipulations[2].surfaceFlow;
  CHECK(f.op == SurfaceFlowOperator::SecondOrder);
  CHECK(f.alpha == -1);
  CHECK(f.beta == 2);
  CHECK(f.pattern == SurfaceFlowPattern::File);
  CHECK(f.patternFile.written == "files/pattern.png");
  CHECK(f.anchors == std::vector<std::array<double, 2>>{{0.25, 0.5}, {0.75, 0.5}});
  CHECK(f.mix == 0.5);
  CHECK(x.manipulations[3].surfaceFlow.op == SurfaceFlowOperator::FirstOrder);
  CHECK(x.manipulations[3].surfaceFlow.gamma == 3);
  CHECK(x.manipulations[3].surfaceFlow.patternScale == 0.2);
  CHECK(x.manipulations[1].loc.line == 38);

  const ExperimentSpec& e = p.experiment;
  CHECK(e.task == TaskKind::TwoAfc);
  CHECK(e.question == "Which looks hazier?");
  CHECK(e.pairs.kind == PairingKind::AllPairs);
  CHECK(e.pairs.sides == SideBalance::Random);
  CHECK(e.correct.choose == CorrectChoice::Higher);
  CHECK(e.correct.variable == "gain");
  CHECK(e.presentation == Presentation::Sequential);
  CHECK(e.feedback);
  CHECK(e.repetitions == 3);
  CHECK(e.order == OrderKind::LatinSquare);
  CHECK_FALSE(e.loopAnimation);
  CHECK(e.blocks.kind == BlockKind::Variable);
  CHECK(e.blocks.variable == "finish");
  CHECK(e.blocks.order == OrderKind::Shuffle);
  CHECK(e.practice.trials == 2);
  CHECK(e.practice.selection == PracticeSelection::First);
  CHECK(e.practice.feedback);
  CHECK(e.breaks.every == 10);
  CHECK(e.breaks.minSeconds == 5);
  CHECK(e.durations.fixationMs == 250);
  CHECK(e.durations.presentationMs == 1500);
  CHECK(e.durations.isiMs == 400);
  CHECK(e.durations.responseWindowMs == 3000);
  CHECK(e.durations.itiMs == 300);
  CHECK(e.keys.left == "1");
  CHECK(e.keys.right == "2");
  CHECK(e.keys.next == "enter");
  CHECK(e.texts.instructions == "Choose the hazier one.");
  CHECK(e.texts.practice == "Practice first.");
  CHECK(e.texts.breakText == "Rest.");
  CHECK(e.texts.end == "Done.");
  const DisplaySpec& d = p.display;
  CHECK(d.viewingDistanceCm == 70);
  CHECK(d.stimulusDeg == 12);
  CHECK(d.background == 0.25);
  CHECK(d.profile.written == "files/display.yaml");
  CHECK(d.monitor == 1);
  CHECK_FALSE(d.fullscreen);

  // All pairs of 4 stimuli; the expected choice is the one with the higher gain.
  std::vector<std::map<std::string, double>> coords;
  for (const auto& st : s) coords.push_back(st.space);
  std::vector<StimulusPair> pairs = formPairs(e, coords);
  REQUIRE(pairs.size() == 6);
  CHECK(pairs[0] == StimulusPair{0, 1, -1});  // same gain: no expected choice
  CHECK(pairs[1] == StimulusPair{0, 2, 2});
}

TEST_CASE("every key of a scratched material is read into its field", "[protocols][good]") {
  Protocol p = load(goodFile("scratched-every-key.yaml"), test::testOptions());
  std::vector<StimulusSpec> s = expand(p);
  REQUIRE(s.size() == 2);
  const ScratchedSpec& m = s[1].stimulus.material.scratched;
  CHECK(m.base.kind == ScratchBaseKind::HazyGloss);
  CHECK(m.base.hazyGloss.alphaW == 0.1);
  CHECK(m.fresnel.k == 7);
  CHECK_FALSE(m.interreflections);
  CHECK(m.tableResolution == 64);
  REQUIRE(m.layers.size() == 2);
  CHECK(m.layers[0].orientationDeg == -30);
  CHECK(m.layers[0].orientationSpreadDeg == 10);
  CHECK(m.layers[0].densityPerCm == 40);
  CHECK(m.layers[0].lengthMm == 5);
  CHECK(m.layers[0].seed == 3);
  CHECK(m.layers[0].profile.widthUm == 15);
  CHECK(m.layers[0].profile.openingDeg == 120);
  CHECK(s[0].stimulus.material.scratched.layers[0].profile.shape == ScratchProfileShape::VGroove);
  CHECK(m.layers[0].profile.shape == ScratchProfileShape::Measured);
  CHECK(m.layers[0].profile.file.written == "files/groove.csv");
  CHECK(m.layers[1].profile.shape == ScratchProfileShape::Rounded);
  CHECK(m.layers[1].profile.depthUm == 10);
  CHECK(s[0].stimulus.shape.curvature == 0.5);
  CHECK(s[0].stimulus.animation.kind == AnimationKind::Turntable);
  CHECK(s[0].stimulus.tonemap.kind == ToneMapKind::Filmic);
  CHECK(s[0].stimulus.tonemap.percentile == 99);
  CHECK(s[0].stimulus.tonemap.percentileTo == 0.8);
  CHECK(p.experiment.scales[0].question == "How scratched is it?");
  CHECK(p.experiment.blocks.kind == BlockKind::Count);
  CHECK(p.experiment.blocks.count == 2);
  CHECK(p.experiment.order == OrderKind::Fixed);
}

TEST_CASE("source images replace the render", "[protocols][good]") {
  Protocol p = load(goodFile("sources.yaml"), test::testOptions());
  std::vector<StimulusSpec> s = expand(p);
  REQUIRE(s.size() == 3);
  REQUIRE(s[0].stimulus.source);
  CHECK(s[0].stimulus.source->image.written == "files/pattern.png");
  CHECK(s[0].params["stimulus"].contains("source"));
  CHECK_FALSE(s[0].params["stimulus"].contains("material"));  // unused blocks are not in the id
}
