#include "experiments/observer.hpp"

#include "core/error.hpp"
#include "core/file_io.hpp"
#include "experiments/yaml_checks.hpp"
#include "core/rng.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <thread>

namespace apparatus::experiments {

namespace {

constexpr std::size_t kMaxModelBytes = 1 << 20;

class ModelParser : YamlChecks {
 public:
  explicit ModelParser(std::string file) : YamlChecks(std::move(file), "observer") {}

  double number(const YAML::Node& node, const std::string& what, double lo, double hi) const {
    if (!node.IsScalar()) fail(node, "type", fmt::format("{} must be a number", what));
    double value = 0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, "type", fmt::format("{} must be a number, not '{}'", what, node.Scalar()));
    }
    if (!std::isfinite(value) || value < lo || value > hi)
      fail(node, "range",
           fmt::format("{} is {}; it must be in [{}, {}]", what, node.Scalar(), lo, hi));
    return value;
  }

  ObserverModel parse(const std::string& source) {
    const YAML::Node root =
        load(source, "fix the YAML syntax at that place", "observer model", "");
    requireMap(root, "an observer model");
    checkKeys(root, "at the top level", {"observer", "name", "description", "ratings", "two_afc"});
    ObserverModel m;
    m.sourceFile = file();
    m.text = source;
    if (!root["observer"])
      throw core::Error("observer.format", "the file does not start with 'observer: 1'", {file()},
                        "observer models begin with the line 'observer: 1'");
    double version = number(root["observer"], "observer (the format version)", 1, 1e9);
    if (version != ObserverModel::kFormatVersion)
      fail(root["observer"], "format",
           fmt::format("observer model format {} is not understood (this apparatus reads {})",
                       version, ObserverModel::kFormatVersion));
    if (!root["name"]) throw core::Error("observer.missing", "the model has no 'name'", {file()});
    m.name = text(root["name"], "name");
    if (root["description"]) m.description = text(root["description"], "description");
    if (!root["ratings"] && !root["two_afc"])
      throw core::Error("observer.missing", "the model has neither 'ratings' nor 'two_afc'",
                        {file()},
                        "add a ratings block for rating protocols, two_afc for 2AFC protocols");
    if (const YAML::Node r = root["ratings"]) {
      requireMap(r, "ratings");
      checkKeys(r, "in ratings", {"noise", "noise_spread", "bias_sd", "scales"});
      if (r["noise"]) m.noise = number(r["noise"], "ratings.noise", 0, 1);
      if (r["noise_spread"])
        m.noiseSpread = number(r["noise_spread"], "ratings.noise_spread", 0, 1);
      if (r["bias_sd"]) m.biasSd = number(r["bias_sd"], "ratings.bias_sd", 0, 1);
      if (!r["scales"]) fail(r, "missing", "ratings has no 'scales'");
      requireMap(r["scales"], "ratings.scales");
      for (const auto& entry : r["scales"]) {
        ObserverScaleModel s;
        s.name = text(entry.first, "a scale name");
        const std::string where = "ratings.scales." + s.name;
        requireMap(entry.second, where);
        checkKeys(entry.second, "in " + where, {"intercept", "weights"});
        if (entry.second["intercept"])
          s.intercept = number(entry.second["intercept"], where + ".intercept", -100, 100);
        if (const YAML::Node w = entry.second["weights"]) {
          requireMap(w, where + ".weights");
          for (const auto& we : w) {
            std::string feature = text(we.first, "a feature name");
            s.weights[feature] = number(we.second, where + ".weights." + feature, -1e6, 1e6);
          }
        }
        if (m.scale(s.name))
          fail(entry.first, "duplicate", fmt::format("scale '{}' is given twice", s.name));
        m.scales.push_back(std::move(s));
      }
      if (m.scales.empty()) fail(r["scales"], "missing", "ratings.scales lists no scale");
    }
    if (const YAML::Node c = root["two_afc"]) {
      requireMap(c, "two_afc");
      checkKeys(c, "in two_afc",
                {"variable", "choose", "function", "pse", "sigma", "sigma_spread", "lapse"});
      ObserverChoiceModel ch;
      if (!c["variable"]) fail(c, "missing", "two_afc has no 'variable'");
      ch.variable = text(c["variable"], "two_afc.variable");
      if (c["choose"]) {
        std::string choose = text(c["choose"], "two_afc.choose");
        if (choose != "lower" && choose != "higher")
          fail(c["choose"], "value", fmt::format("two_afc.choose is '{}'", choose),
               "write 'lower' or 'higher'");
        ch.chooseHigher = choose == "higher";
      }
      if (c["function"]) {
        std::string f = text(c["function"], "two_afc.function");
        if (f == "cumulative-gaussian")
          ch.function = PsychometricFunction::CumulativeGaussian;
        else if (f == "logistic")
          ch.function = PsychometricFunction::Logistic;
        else
          fail(c["function"], "value", fmt::format("two_afc.function is '{}'", f),
               "write 'cumulative-gaussian' or 'logistic'");
      }
      if (c["pse"]) ch.pse = number(c["pse"], "two_afc.pse", -1e6, 1e6);
      if (!c["sigma"]) fail(c, "missing", "two_afc has no 'sigma'");
      ch.sigma = number(c["sigma"], "two_afc.sigma", 1e-9, 1e6);
      if (c["sigma_spread"])
        ch.sigmaSpread = number(c["sigma_spread"], "two_afc.sigma_spread", 0, 1e6);
      if (c["lapse"]) ch.lapse = number(c["lapse"], "two_afc.lapse", 0, 1);
      m.choice = ch;
    }
    return m;
  }

};

double normal(core::Pcg32& rng) {
  // Box-Muller; 1 - u keeps the logarithm finite.
  double u = 1.0 - rng.nextDouble(), v = rng.nextDouble();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * v);
}

core::Pcg32 rngFor(std::uint64_t seed, const std::string& name) {
  return core::Pcg32(core::deriveSeed(seed, name), core::hash64(name));
}

double feature(const std::map<std::string, double>& features, const std::string& name) {
  auto it = features.find(name);
  APPARATUS_CHECK(it != features.end());  // checkObserverFits ran before the session
  return it->second;
}

void flatten(const nlohmann::json& j, const std::string& prefix,
             std::map<std::string, double>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) flatten(j[i], fmt::format("{}[{}]", prefix, i), out);
  } else if (j.is_number()) {
    out.emplace(prefix, j.get<double>());
  } else if (j.is_boolean()) {
    out.emplace(prefix, j.get<bool>() ? 1.0 : 0.0);
  }
}

}  // namespace

const ObserverScaleModel* ObserverModel::scale(const std::string& n) const {
  for (const auto& s : scales)
    if (s.name == n) return &s;
  return nullptr;
}

ObserverModel parseObserverModel(const std::string& text, const std::string& fileName) {
  return ModelParser(fileName).parse(text);
}

ObserverModel loadObserverModel(const std::filesystem::path& file) {
  return parseObserverModel(core::readFile(file, kMaxModelBytes), file.string());
}

std::map<std::string, double> stimulusFeatures(const stimuli::ManifestStimulus& s) {
  std::map<std::string, double> out(s.space.begin(), s.space.end());
  for (const char* group : {"correlates", "derived"})
    if (s.params.is_object() && s.params.contains(group) && s.params[group].is_object())
      for (auto it = s.params[group].begin(); it != s.params[group].end(); ++it)
        if (it.value().is_number()) out.emplace(it.key(), it.value().get<double>());
  flatten(s.params, "", out);
  return out;
}

void checkObserverFits(const ObserverModel& model, const protocols::ExperimentSpec& experiment,
                       const stimuli::Manifest& manifest) {
  const core::FileLoc loc{model.sourceFile};
  std::vector<std::string> needed;
  if (experiment.task == protocols::TaskKind::Rating) {
    if (model.scales.empty())
      throw core::Error("observer.no-ratings",
                        fmt::format("observer '{}' has no ratings block", model.name), loc,
                        "this protocol is a rating task: add ratings.scales to the model");
    for (const auto& s : experiment.scales) {
      const ObserverScaleModel* m = model.scale(s.name);
      if (!m)
        throw core::Error("observer.missing-scale",
                          fmt::format("observer '{}' has no model for the protocol's scale '{}'",
                                      model.name, s.name),
                          loc, fmt::format("add ratings.scales.{} to the model", s.name));
      for (const auto& [f, w] : m->weights) needed.push_back(f);
    }
  } else {
    if (!model.choice)
      throw core::Error("observer.no-two-afc",
                        fmt::format("observer '{}' has no two_afc block", model.name), loc,
                        "this protocol is a 2AFC task: add a two_afc block to the model");
    needed.push_back(model.choice->variable);
  }
  for (const auto& s : manifest.stimuli) {
    auto features = stimulusFeatures(s);
    for (const auto& f : needed)
      if (!features.count(f)) {
        std::vector<std::string> names;
        for (const auto& [name, v] : features)
          if (name.find('.') == std::string::npos) names.push_back(name);
        throw core::Error(
            "observer.missing-feature",
            fmt::format("observer '{}' uses '{}', which stimulus '{}' does not have", model.name, f,
                        s.id),
            loc,
            fmt::format("use a space variable, a correlate written into the manifest's "
                        "params.correlates, or a dotted params path; this stimulus has: {}",
                        fmt::join(names, ", ")));
      }
  }
}

// ---------------------------------------------------------------------------------------------

SimulatedObserver::SimulatedObserver(const ObserverModel& model, std::uint64_t seed)
    : m_model(&model), m_seed(seed) {
  core::Pcg32 rng = rngFor(seed, "observer");
  m_noiseSd = std::max(0.0, model.noise + model.noiseSpread * normal(rng));
  for (const auto& s : model.scales) m_bias[s.name] = model.biasSd * normal(rng);
  if (model.choice)
    m_choiceSigma = std::max(1e-6, model.choice->sigma + model.choice->sigmaSpread * normal(rng));
}

double SimulatedObserver::bias(const std::string& scale) const {
  auto it = m_bias.find(scale);
  return it == m_bias.end() ? 0.0 : it->second;
}

std::vector<double> SimulatedObserver::rate(const std::vector<std::string>& scales,
                                            const std::map<std::string, double>& features,
                                            int trialIndex) const {
  core::Pcg32 rng = rngFor(m_seed, fmt::format("trial/{}", trialIndex));
  std::vector<double> out;
  for (const auto& name : scales) {
    const ObserverScaleModel* s = m_model->scale(name);
    APPARATUS_CHECK(s != nullptr);
    double latent = s->intercept + bias(name) + m_noiseSd * normal(rng);
    for (const auto& [f, w] : s->weights) latent += w * feature(features, f);
    out.push_back(std::clamp(latent, 0.0, 1.0));
  }
  return out;
}

double SimulatedObserver::probabilitySecond(const std::map<std::string, double>& first,
                                            const std::map<std::string, double>& second) const {
  APPARATUS_CHECK(m_model->choice.has_value());
  const ObserverChoiceModel& c = *m_model->choice;
  double v0 = feature(first, c.variable), v1 = feature(second, c.variable);
  double d = c.chooseHigher ? v1 - v0 : v0 - v1;
  double x = (d - c.pse) / m_choiceSigma;
  double f = c.function == PsychometricFunction::CumulativeGaussian
                 ? 0.5 * std::erfc(-x / std::numbers::sqrt2)
                 : 1.0 / (1.0 + std::exp(-x));
  return c.lapse / 2 + (1 - c.lapse) * f;
}

int SimulatedObserver::choose(const std::map<std::string, double>& first,
                              const std::map<std::string, double>& second, int trialIndex) const {
  core::Pcg32 rng = rngFor(m_seed, fmt::format("trial/{}", trialIndex));
  return rng.nextDouble() < probabilitySecond(first, second) ? 1 : 0;
}

// ---------------------------------------------------------------------------------------------

SimulatedPresenter::SimulatedPresenter(const ObserverModel& model,
                                       const stimuli::Manifest& manifest, std::uint64_t seed)
    : m_observer(model, seed) {
  for (const auto& s : manifest.stimuli) m_features[s.id] = stimulusFeatures(s);
  // Test-only knob: lets a test interrupt a simulated session while a trial is on screen.
  if (const char* delay = std::getenv("APPARATUS_SIMULATED_TRIAL_MS"))
    m_delayMs = std::max(0, std::atoi(delay));
}

ScreenResult SimulatedPresenter::showInstructions(const TextView&) {
  return {};
}
ScreenResult SimulatedPresenter::showBreak(const BreakView&) {
  return {};
}

TrialResult SimulatedPresenter::present(const TrialView& trial) {
  TrialResult r;
  r.onsetNs = steadyNowNs();
  r.onsetUtcNs = utcNowNs();
  if (m_delayMs > 0) std::this_thread::sleep_for(std::chrono::milliseconds(m_delayMs));
  auto featuresOf = [&](std::size_t position) -> const std::map<std::string, double>& {
    auto it = m_features.find(trial.stimulusIds.at(position));
    APPARATUS_CHECK(it != m_features.end());
    return it->second;
  };
  if (trial.kind == TrialKind::Rating) {
    std::vector<std::string> names;
    for (const auto& s : trial.scales) names.push_back(s.name);
    auto values = m_observer.rate(names, featuresOf(0), trial.index);
    const std::int64_t now = steadyNowNs();
    for (std::size_t i = 0; i < names.size(); ++i)
      r.ratings.push_back({names[i], values[i], now, now, 1});
  } else {
    int position = m_observer.choose(featuresOf(0), featuresOf(1), trial.index);
    r.choice = Choice{position, trial.responseKeys.at(std::size_t(position)), steadyNowNs()};
  }
  r.responseNs = steadyNowNs();
  r.rtMs = double(r.responseNs - r.onsetNs) / 1e6;
  return r;
}

}  // namespace apparatus::experiments
