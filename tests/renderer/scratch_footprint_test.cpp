// The pixel footprint that spatially varying materials receive (renderer/spatial_shading.hpp):
// checked against the analytic footprint of orthographic and perspective cameras on a plane,
// and, through a whole render, against what a footprint of the right size predicts pixel by
// pixel for a scratched plate (seed section 3.2.2: alpha_s is integrated over the pixel's
// footprint, so its size sets how much of the scratch pattern each pixel averages).
#include "materials/lambertian.hpp"
#include "materials/scratch_table_cache.hpp"
#include "materials/scratched.hpp"
#include "renderer/camera.hpp"
#include "renderer/render.hpp"
#include "renderer/spatial_shading.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace apparatus;
using namespace apparatus::renderer;

namespace {

// A material that keeps the surface point the renderer hands it and shades as a grey diffuse
// surface: it lets the test read the footprint that shadeSpatial computed.
class FootprintProbe final : public materials::SpatialBsdf {
 public:
  const materials::Bsdf& at(const materials::SurfacePoint& point,
                            materials::BsdfSlot&) const override {
    m_last = point;
    return m_grey;
  }
  core::Rgb eval(const Vec3& wo, const Vec3& wi) const override { return m_grey.eval(wo, wi); }
  double pdf(const Vec3& wo, const Vec3& wi) const override { return m_grey.pdf(wo, wi); }
  std::optional<materials::BsdfSample> sample(const Vec3& wo, double u1, double u2,
                                              double uLobe) const override {
    return m_grey.sample(wo, u1, u2, uLobe);
  }
  const materials::SurfacePoint& last() const { return m_last; }

 private:
  materials::Lambertian m_grey{core::Rgb{0.5, 0.5, 0.5}};
  mutable materials::SurfacePoint m_last;
};

// Where `ray` meets the plane z = 0.
Vec3 onPlane(const Ray& ray) {
  const double t = -ray.origin.z / ray.dir.z;
  return ray.origin + ray.dir * t;
}

materials::SurfacePoint footprintAt(const Camera& camera, int size, double x, double y,
                                    const ObjectPose& pose = {}) {
  PlateShape plate;
  plate.curvature = 0;
  const SurfaceParametrization surface(plate, pose);
  const CameraModel model(camera, size, size);
  const Ray ray = model.generate(x, y), dx = model.generate(x + 1, y),
            dy = model.generate(x, y + 1);
  FootprintProbe probe;
  materials::BsdfSlot slot;
  const Vec3 n{0, 0, 1};
  shadeSpatial(probe, surface, onPlane(ray), n, n, &dx, &dy, slot);
  return probe.last();
}

}  // namespace

TEST_CASE("an orthographic pixel's footprint on a plane is its analytic parallelogram",
          "[scratch][renderer]") {
  // Camera at elevation e looking at the plate's centre: a raster step right moves 2F/W along
  // the plate's x; a step down moves 2F/H down the view plane, which the plane, tilted by e
  // from it, stretches by 1/cos(e).
  const double e = 35, framing = 0.4;
  const int size = 64;
  Camera camera;
  camera.projection = Projection::Orthographic;
  camera.framing = framing;
  camera.elevationDeg = e;
  const double step = 2 * framing / size, stretch = 1 / std::cos(e * core::kPi / 180);

  for (auto [x, y] : {std::pair{32.0, 32.0}, {5.25, 50.5}, {60.0, 3.75}}) {
    const materials::SurfacePoint p = footprintAt(camera, size, x, y);
    INFO("raster (" << x << ", " << y << ")");
    REQUIRE_FALSE(p.farField);
    CHECK(p.u == Approx((2 * x / size - 1) * framing).margin(1e-12));
    CHECK(p.v == Approx((1 - 2 * y / size) * framing * stretch).margin(1e-12));
    CHECK(p.dudx == Approx(step).epsilon(1e-9));
    CHECK(p.dvdx == Approx(0).margin(1e-12));
    CHECK(p.dudy == Approx(0).margin(1e-12));
    CHECK(p.dvdy == Approx(-step * stretch).epsilon(1e-9));
    // A flat plate is parametrised by arc length: the identity Jacobian.
    CHECK(p.j00 == Approx(1));
    CHECK(p.j11 == Approx(1));
    CHECK(p.j01 == Approx(0).margin(1e-12));
    CHECK(p.j10 == Approx(0).margin(1e-12));
  }

  SECTION("a plate turned about its normal sees the same footprint in its own axes") {
    const double roll = 25, r = roll * core::kPi / 180;
    ObjectPose pose;
    pose.rollDeg = roll;
    const materials::SurfacePoint p = footprintAt(camera, size, 20.5, 41, pose);
    // World offsets (step, 0) and (0, -step * stretch) expressed in axes turned by `roll`.
    CHECK(p.dudx == Approx(step * std::cos(r)).epsilon(1e-9));
    CHECK(p.dvdx == Approx(-step * std::sin(r)).epsilon(1e-9));
    CHECK(p.dudy == Approx(-step * stretch * std::sin(r)).epsilon(1e-9));
    CHECK(p.dvdy == Approx(-step * stretch * std::cos(r)).epsilon(1e-9));
  }
}

TEST_CASE("a perspective pixel's footprint on a plane follows the distance and the tilt",
          "[scratch][renderer]") {
  // Eye at distance D, elevation e, looking at the origin; one pixel is an angle step
  // d = 2 tan(fov / 2) / H on the view plane at unit distance. The ray through the centre
  // pixel's right neighbour meets the plane D d along x; the one through its lower neighbour,
  // aimed d lower, meets it D d / (cos e - d sin e) down the plate.
  for (auto [distance, e] : {std::pair{3.0, 35.0}, {12.0, 60.0}}) {
    Camera camera;
    camera.projection = Projection::Perspective;
    camera.fovDeg = 30;
    camera.distance = distance;
    camera.elevationDeg = e;
    const int size = 64;
    const double d = 2 * std::tan(15 * core::kPi / 180) / size, el = e * core::kPi / 180;
    const materials::SurfacePoint p = footprintAt(camera, size, 32, 32);
    INFO("distance " << distance << ", elevation " << e);
    REQUIRE_FALSE(p.farField);
    CHECK(p.u == Approx(0).margin(1e-12));
    CHECK(p.v == Approx(0).margin(1e-12));
    CHECK(p.dudx == Approx(distance * d).epsilon(1e-9));
    CHECK(p.dvdx == Approx(0).margin(1e-12));
    CHECK(p.dudy == Approx(0).margin(1e-12));
    CHECK(p.dvdy == Approx(-distance * d / (std::cos(el) - d * std::sin(el))).epsilon(1e-9));
  }
}

namespace {

// A flat plate with sparse scratches along u over a black base, under a uniform white probe:
// every point sees the same view direction and lighting, so a pixel's value is the scratch
// lobe's albedo times the mean, over the pixel's samples, of alpha_s over each sample's
// footprint.
constexpr double kCmPerUnit = 5;
constexpr double kFraming = 0.1;  // a 0.2-unit (1 cm) view: pixels of 1/40 cm
constexpr double kElevationDeg = 35;
constexpr int kSize = 40;

materials::ScratchLayerGeometry sparseLayer() {
  materials::ScratchLayerGeometry g;
  g.orientationRad = 0;  // along u: the footprint is a box of the layer frame, alpha_s exact
  g.densityPerCm = 20;   // rows 1/20 cm apart, 2 pixels
  g.lengthCm = 0.12;     // about 5 pixels long
  g.widthCm = 40e-4;
  g.seed = 11;
  return g;
}

Scene sparsePlate() {
  materials::ScratchSimulationSettings sim;
  sim.resolution = 32;
  sim.raysPerBin = 512;
  auto table =
      materials::loadOrSimulateScratchTable(materials::vGrooveProfile(40, 12), sim, {}, true).table;
  materials::ScratchedParams params;
  params.base = std::make_shared<materials::Lambertian>(core::Rgb{0, 0, 0});
  params.cmPerUnit = kCmPerUnit;
  materials::ScratchedLayer layer;
  layer.geometry = sparseLayer();
  layer.brdf = std::make_shared<materials::ScratchBrdf>(*table, 0.03);
  params.layers.push_back(layer);

  Scene scene;
  PlateShape plate;
  plate.curvature = 0;
  plate.resolution = 4;
  scene.shape = plate;
  scene.material = std::make_shared<materials::ScratchedMaterial>(params);
  scene.lighting = ProceduralLight{EnvironmentPreset::Uniform, 0, 1};
  scene.camera.projection = Projection::Orthographic;
  scene.camera.framing = kFraming;
  scene.camera.elevationDeg = kElevationDeg;
  return scene;
}

// Expected value of each pixel up to the lobe's albedo, for a footprint `scale` times the
// pixel's analytic one: alpha_s over the footprint, averaged over 16 x 16 sample positions.
std::vector<double> predictedCoverage(double scale) {
  const materials::ScratchLayer layer(sparseLayer());
  const double step = 2 * kFraming / kSize * kCmPerUnit;
  const double stretch = 1 / std::cos(kElevationDeg * core::kPi / 180);
  std::vector<double> out(std::size_t(kSize) * kSize);
  constexpr int kGrid = 16;
  for (int py = 0; py < kSize; ++py)
    for (int px = 0; px < kSize; ++px) {
      double sum = 0;
      for (int j = 0; j < kGrid; ++j)
        for (int i = 0; i < kGrid; ++i) {
          const double x = px + (i + 0.5) / kGrid, y = py + (j + 0.5) / kGrid;
          materials::Footprint f;
          f.u = (2 * x / kSize - 1) * kFraming * kCmPerUnit;
          f.v = (1 - 2 * y / kSize) * kFraming * kCmPerUnit * stretch;
          f.dudx = scale * step;
          f.dvdy = -scale * step * stretch;
          sum += layer.coverage(f);
        }
      out[std::size_t(py) * kSize + std::size_t(px)] = sum / (kGrid * kGrid);
    }
  return out;
}

struct Fit {
  double albedo = 0;  // least-squares factor between prediction and render
  double misfit = 0;  // squared residuals over the render's own variance, summed over pixels
};

Fit fitRender(const Film& film, const std::vector<double>& predicted) {
  double rp = 0, pp = 0;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    rp += film.rgb[3 * i] * predicted[i];
    pp += predicted[i] * predicted[i];
  }
  Fit fit;
  fit.albedo = rp / pp;
  double residual = 0, variance = 0;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    const double r = film.rgb[3 * i] - fit.albedo * predicted[i];
    residual += r * r;
    variance += film.variance[3 * i];
  }
  fit.misfit = residual / variance;
  return fit;
}

}  // namespace

TEST_CASE("each pixel of a scratched plate averages alpha_s over its own footprint",
          "[scratch][renderer]") {
  // The renderer's footprint reaches the material through the camera's ray differentials
  // (render.cpp) and their intersection with the tangent plane (spatial_shading.cpp). Pixel by
  // pixel, the render must match the prediction made with the analytic footprint, up to its
  // own noise; a footprint twice too large or too small predicts a different pattern (more or
  // less blurred across the 2-pixel row spacing) and must fit visibly worse.
  RenderSettings s;
  s.width = s.height = kSize;
  s.noiseTarget = 0;
  s.minSpp = s.maxSpp = 512;
  s.filter = PixelFilter::Box;
  s.threads = 2;
  s.maxDepth = 1;
  s.outputs.layers = false;
  s.outputs.normal = false;
  s.outputs.depth = false;
  const Film film = Renderer(sparsePlate()).renderFrame(0, s);
  for (std::size_t i = 0; i < film.alpha.size(); ++i) REQUIRE(film.alpha[i] == 1);

  const Fit right = fitRender(film, predictedCoverage(1));
  const Fit large = fitRender(film, predictedCoverage(2));
  const Fit small = fitRender(film, predictedCoverage(0.5));
  INFO("squared residuals over the render's variance: right footprint "
       << right.misfit << " (albedo " << right.albedo << "), twice as large " << large.misfit
       << ", half as large " << small.misfit);
  REQUIRE(right.albedo > 0);
  // The residuals of the right footprint are the render's noise (the sum is about 1 for
  // independent samples; quasi-random sample positions make it smaller).
  CHECK(right.misfit < 1.5);
  // The test tells a wrong footprint apart.
  CHECK(large.misfit > 4 * right.misfit + 1);
  CHECK(small.misfit > 4 * right.misfit + 1);
}
