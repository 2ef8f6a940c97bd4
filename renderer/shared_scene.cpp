#include "renderer/shared_scene.hpp"

#include "renderer/procedural_environment.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <system_error>

namespace apparatus::renderer {
namespace {

// Entries by key; those only the cache holds beyond kKeepSharedScenes go, least recently used
// first. A build runs outside the lock (it may use TBB, whose waiting threads take other work);
// two renderers racing for one key may both build it, and the first to finish is kept.
template <typename T>
class SharedCache {
 public:
  template <typename Make>
  std::shared_ptr<const T> get(const std::string& key, Make&& make) {
    {
      std::lock_guard lock(m_mutex);
      if (auto it = m_entries.find(key); it != m_entries.end()) {
        it->second.lastUse = ++m_clock;
        return it->second.value;
      }
    }
    std::shared_ptr<const T> made = make();
    std::lock_guard lock(m_mutex);
    ++m_built;
    auto [it, inserted] = m_entries.try_emplace(key, Entry{made, 0});
    it->second.lastUse = ++m_clock;
    if (inserted) trim(it->first);
    return it->second.value;
  }
  std::size_t size() {
    std::lock_guard lock(m_mutex);
    return m_entries.size();
  }
  std::size_t built() {
    std::lock_guard lock(m_mutex);
    return m_built;
  }
  void clear() {
    std::lock_guard lock(m_mutex);
    m_entries.clear();
  }

 private:
  struct Entry {
    std::shared_ptr<const T> value;
    std::uint64_t lastUse = 0;
  };
  // Room for the new entry `added` once its renderer lets it go: at most kKeepSharedScenes - 1
  // others that nobody holds.
  void trim(const std::string& added) {
    for (;;) {
      std::size_t unheld = 1;
      auto oldest = m_entries.end();
      for (auto it = m_entries.begin(); it != m_entries.end(); ++it) {
        if (it->first == added || it->second.value.use_count() > 1) continue;
        ++unheld;
        if (oldest == m_entries.end() || it->second.lastUse < oldest->second.lastUse) oldest = it;
      }
      if (unheld <= kKeepSharedScenes) return;
      m_entries.erase(oldest);
    }
  }
  std::mutex m_mutex;
  std::map<std::string, Entry> m_entries;
  std::uint64_t m_clock = 0;
  std::size_t m_built = 0;
};

SharedCache<Geometry> g_geometries;
SharedCache<EnvironmentLight> g_environments;

// The key of a shape in a pose, or nullopt for a shape read from a file (not shared).
std::optional<std::string> geometryKey(const Shape& shape, const ObjectPose& pose) {
  const std::string posed =
      fmt::format(" pose {:a} {:a} {:a}", pose.yawDeg, pose.pitchDeg, pose.rollDeg);
  return std::visit(
      [&](const auto& s) -> std::optional<std::string> {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, BlobShape>)
          return fmt::format("blob {} {:a} {} {}", s.seed, s.bumpiness, s.detail, s.subdivisions) +
                 posed;
        else if constexpr (std::is_same_v<T, SphereShape>)
          return "sphere" + posed;
        else if constexpr (std::is_same_v<T, PlateShape>)
          return fmt::format("plate {:a} {:a} {}", s.curvature, s.size, s.resolution) + posed;
        else
          return std::nullopt;
      },
      shape);
}

}  // namespace

std::shared_ptr<const Geometry> sharedGeometry(const Shape& shape, const ObjectPose& pose) {
  auto make = [&] { return std::make_shared<const Geometry>(shape, pose); };
  const auto key = geometryKey(shape, pose);
  return key ? g_geometries.get(*key, make) : make();
}

std::shared_ptr<const EnvironmentLight> sharedEnvironment(const Lighting& lighting) {
  if (const auto* map = std::get_if<EnvironmentMapLight>(&lighting)) {
    if (map->image)
      return std::make_shared<const EnvironmentLight>(*map->image, map->intensity,
                                                      map->path.string());
    auto make = [&] {
      return std::make_shared<const EnvironmentLight>(
          EnvironmentLight::load(map->path, map->intensity));
    };
    // A file that cannot be examined is not shared: loading it names the problem.
    std::error_code e1, e2, e3;
    const auto path = std::filesystem::canonical(map->path, e1);
    const auto size = std::filesystem::file_size(map->path, e2);
    const auto time = std::filesystem::last_write_time(map->path, e3);
    if (e1 || e2 || e3) return make();
    return g_environments.get(fmt::format("map {} {} {} {:a}", path.string(), size,
                                          time.time_since_epoch().count(), map->intensity),
                              make);
  }
  const auto& procedural = std::get<ProceduralLight>(lighting);
  return g_environments.get(
      fmt::format("procedural {} {:a}", presetName(procedural.preset), procedural.intensity), [&] {
        return std::make_shared<const EnvironmentLight>(
            makeProceduralEnvironment(procedural.preset), procedural.intensity,
            std::string("procedural ") + std::string(presetName(procedural.preset)));
      });
}

SharedSceneCounts sharedSceneCounts() {
  return {g_geometries.size(), g_environments.size(), g_geometries.built(), g_environments.built()};
}

void clearSharedScenes() {
  g_geometries.clear();
  g_environments.clear();
}

}  // namespace apparatus::renderer
