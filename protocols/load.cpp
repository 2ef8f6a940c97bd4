// load(): text -> YamlNode tree -> typed Protocol, with every problem collected.
#include "protocols/evaluator.hpp"
#include "protocols/loader.hpp"
#include "protocols/space.hpp"
#include "protocols/stimulus_spec.hpp"

#include "core/file_io.hpp"
#include "core/paths.hpp"

#include <system_error>

namespace apparatus::protocols {

namespace fs = std::filesystem;

namespace {

bool validName(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  auto ok = [](char c, bool first) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           (!first && (c == '-' || c == '_' || c == '.'));
  };
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!ok(s[i], i == 0)) return false;
  return true;
}

void readTop(Reader& r, const YamlNode& root, Protocol& p, detail::StimulusTemplate& tmpl) {
  core::FileLoc fileLoc{r.file(), 1, 1};
  if (!root.isMap()) {
    r.error("protocol.type",
            fmt::format(
                "a protocol must be a map of settings (apparatus:, name:, stimuli:, ...), got {}",
                root.describe()),
            r.at(root), "start from one of the shipped protocols in protocols/");
    return;
  }
  Block<Protocol> top(r, &root, "", "", p, {}, fileLoc);
  if (const YamlNode* version = top.get("apparatus")) {
    auto nv = r.number(*version, "apparatus", false);
    if (nv && nv->value != Protocol::kFormatVersion) {
      r.error(
          "protocol.version",
          fmt::format("this file is protocol format version {}; this apparatus reads version {}",
                      formatNumber(nv->value), Protocol::kFormatVersion),
          r.at(*version),
          fmt::format("write `apparatus: {}` and check docs/protocols.md, or update apparatus",
                      Protocol::kFormatVersion));
    }
  } else {
    top.missing("apparatus", "1");
  }
  top.text("name", &Protocol::name, Need::Required, TextRule::Line);
  if (top.has("name") && !p.name.empty() && !validName(p.name)) {
    r.error("protocol.name",
            fmt::format("name '{}' is not a valid protocol name", printableText(p.name)),
            r.at(*root.find("name")),
            "use 1 to 64 lower-case letters, digits, '-', '_' or '.', starting with a letter or "
            "digit, e.g. hazy-gloss-rating");
  }
  top.text("title", &Protocol::title);
  top.text("description", &Protocol::description);
  top.seed("seed", &Protocol::seed);

  // stimuli: the space and the definitions first, so that the blocks can refer to them.
  const YamlNode* stimuliNode = top.get("stimuli");
  if (!stimuliNode) {
    top.missing("stimuli", "{space: ..., material: ..., shape: ..., lighting: ...}");
  } else {
    Block<StimulusParams> blocks(r, stimuliNode, "stimuli", "", p.stimuli.base,
                                 [](StimulusParams& s) -> StimulusParams& { return s; },
                                 top.keyLoc("stimuli"));
    p.stimuli.loc = blocks.loc();
    if (blocks.given()) {
      readSpace(r, blocks.get("space"), blocks.loc(), p.stimuli.space);
      readDefinitions(r, blocks.get("define"), p.stimuli, tmpl);
      r.setStimulusContext(&p.stimuli.space, &tmpl);
      readStimulusBlocks(blocks);
      blocks.finish();
    }
  }
  if (const YamlNode* e = top.get("experiment")) {
    readExperiment(r, e, top.keyLoc("experiment"), p.experiment, p.stimuli.space);
  } else {
    top.missing("experiment", "{task: rating, scales: [...]}");
  }
  readDisplay(r, top.get("display"), top.keyLoc("display"), p.display);
  top.finish();
}

// A problem with the file as a whole (no line): thrown at once.
[[noreturn]] void failWhole(std::string code, std::string message, const std::string& file,
                            std::string hint) {
  Diagnostic d;
  d.code = std::move(code);
  d.message = std::move(message);
  d.loc.file = file;
  d.hint = std::move(hint);
  std::vector<Diagnostic> all;
  all.push_back(std::move(d));
  throw ProtocolError(std::move(all));
}

}  // namespace

void validatePoints(const Protocol& protocol, Diagnostics& diagnostics) {
  Evaluator evaluator(protocol);
  StimulusParams params = protocol.stimuli.base;
  std::vector<Evaluator::Failure> failures;
  auto report = [&](std::vector<char>& reported, std::size_t& count) {
    for (auto& f : failures) {
      if (reported[f.id]) continue;
      reported[f.id] = 1;
      ++count;
      diagnostics.error(f.problem.code, f.problem.message, f.loc, f.problem.hint);
    }
    failures.clear();
  };
  std::vector<char> reported(evaluator.slotCount(), 0);
  std::size_t count = 0;
  if (!evaluator.dependsOnSpace()) {
    // Every stimulus has the same blocks: check them once (definitions still per point).
    for (SpaceWalker w(protocol.stimuli.space); !w.done() && protocol.stimuli.definitions.size();
         w.next()) {
      evaluator.apply(w.levels(), params, &failures);
      report(reported, count);
      if (count >= protocol.stimuli.definitions.size()) break;
    }
    evaluator.check(params, nullptr, &failures);
    report(reported, count);
    return;
  }
  for (SpaceWalker w(protocol.stimuli.space); !w.done(); w.next()) {
    evaluator.apply(w.levels(), params, &failures);
    evaluator.check(params, &w.levels(), &failures);
    report(reported, count);
    if (count == reported.size() || diagnostics.count() >= Diagnostics::kMaxReported) break;
  }
}

Protocol loadFromString(const std::string& text, const std::string& name, const fs::path& folder,
                        const LoadOptions& options) {
  Diagnostics diagnostics;
  std::string file = options.displayName.empty() ? name : options.displayName;

  Protocol p;
  p.file = name;
  std::error_code ec;
  fs::path absFolder = fs::absolute(folder.empty() ? fs::path(".") : folder, ec);
  p.folder = ec ? folder : absFolder.lexically_normal();
  if (p.folder.has_parent_path() && p.folder.filename().empty()) p.folder = p.folder.parent_path();
  p.text = text;

  PathContext paths;
  paths.folder = p.folder;
  paths.assetsDir = options.assetsDir.empty() ? core::assetsDir() : options.assetsDir;
  paths.assetsDir = fs::absolute(paths.assetsDir, ec).lexically_normal();
  paths.allowOutside = options.allowOutsidePaths;
  paths.checkFiles = options.checkFiles;

  auto root = parseYaml(text, file, diagnostics);
  if (!root) diagnostics.throwIfAny();

  auto tmpl = std::make_shared<detail::StimulusTemplate>();
  tmpl->paths = paths;
  Reader reader(diagnostics, file, paths);
  readTop(reader, *root, p, *tmpl);
  // Whole-space checks only make sense on a protocol whose parts all read cleanly.
  if (diagnostics.ok()) {
    p.stimuli.compiled = tmpl;
    for (const auto& b : tmpl->numbers)
      p.stimuli.bindings.push_back({b.path, b.expr.canonical(), b.loc});
    for (const auto& b : tmpl->texts)
      p.stimuli.bindings.push_back({b.path, b.text.canonical(), b.loc});
    validatePoints(p, diagnostics);
  }
  diagnostics.throwIfAny();
  p.hash = protocolHash(p);
  return p;
}

Protocol load(const fs::path& path, const LoadOptions& options) {
  std::string display = options.displayName.empty() ? path.string() : options.displayName;
  std::error_code ec;
  if (fs::is_directory(path, ec))
    failWhole("protocol.not-a-file", "this is a folder, not a protocol file", display,
              "pass the .yaml file itself");
  auto size = fs::file_size(path, ec);
  if (!ec && size > kMaxFileBytes)
    failWhole("protocol.too-large",
              fmt::format("the file is {} bytes; a protocol may have at most {} bytes", size,
                          kMaxFileBytes),
              display, "a protocol needs far less; use ranges instead of long lists");
  std::string text;
  try {
    text = core::readFile(path, kMaxFileBytes);
  } catch (const core::Error& e) {
    if (e.code() == "file.not-found")
      failWhole("protocol.file-not-found", "no such protocol file", display,
                "check the path; the shipped protocols are in protocols/");
    failWhole(e.code(), e.message(), display,
              e.hint().empty() ? std::string("check the file") : e.hint());
  }
  LoadOptions named = options;
  named.displayName = display;
  return loadFromString(text, path.string(), path.parent_path(), named);
}

}  // namespace apparatus::protocols
